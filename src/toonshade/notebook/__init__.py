"""toonshade in Jupyter: pictures and turntables that display themselves, an
orbiting viewer.

    toonshade.show(model, style="cel", yaw=30)          # an Image: _repr_png_, .save(path), np.asarray
    toonshade.show(model, turns=1, frames=60)            # an Animation: an inline looping MP4
    toonshade.Viewer(model, style="ink", size=(480, 400))  # drag / wheel / double-click (jupyter_rfb)

``Mesh`` shows a summary table and a small ``cel`` thumbnail. Needs nothing
beyond toonshade for pictures and animations; the viewer needs the
``notebook`` extra (``pip install 'toonshade[notebook]'``)."""
from .core import NotebookError, as_mesh, make_style, settings_list, shared_renderer, show
from .media import Animation, Image
from .summary import mesh_html
from .viewer import Viewer, widgets_available

__all__ = ["Animation", "Image", "NotebookError", "Viewer", "as_mesh", "make_style", "mesh_html",
           "settings_list", "shared_renderer", "show", "widgets_available"]
