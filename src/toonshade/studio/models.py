"""Models in the studio: reading the Model tab's text or an upload, and what the tab shows."""
from __future__ import annotations

import hashlib
import io
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from ..mesh import Mesh, ModelError, load
from .workspace import safe_model_name

#: models whose text is larger than this are summarised in the Model tab, not shown
EDITABLE_LIMIT = 2 * 1024 * 1024
TEXT_FORMATS = {".json", ".js", ".obj", ".ply", ".stl", ".off", ".gltf"}


@dataclass
class LoadedModel:
    mesh: Mesh
    name: str                 # display name (a file name, never a server path)
    key: str                  # content hash: the render process caches meshes by it
    size: int                 # bytes of the source
    text: str | None          # editable text, or None when summarised
    notes: list[str] = field(default_factory=list)   # the readers' warnings (e.g. a material library not found)
    #: where the server itself opened the file (a shipped example, the command line's MODEL): side
    #: files it names (an OBJ's material library and textures) are read next to it. Never set from
    #: anything a browser sends: uploads and the Model tab's text of an upload have none.
    origin: Path | None = None


def load_model(data: bytes, name: str, origin: Path | None = None) -> LoadedModel:
    """Read model bytes named ``name`` (its extension picks the reader); raises ModelError.

    ``origin``: the server-side path the bytes came from, so that side files
    (MTL, textures) resolve; only for files the server opened itself."""
    name = safe_model_name(name)
    stream = io.BytesIO(data)
    # load() names the file in its messages (by its name only) and picks the format from it
    stream.name = str(origin) if origin is not None else name
    with warnings.catch_warnings(record=True) as caught:     # shown in the Model tab instead
        warnings.simplefilter("always")
        try:
            mesh = load(stream)
        except ModelError:
            raise
        except Exception as exc:             # noqa: BLE001 - a reader's own failure is still the file's problem
            raise ModelError(name, None, f"cannot be read ({type(exc).__name__}: {exc})") from exc
    if mesh.triangle_count == 0:
        raise ModelError(name, None, "the model has no triangles to draw")
    return LoadedModel(mesh=mesh, name=name, key=hashlib.sha256(data).hexdigest(), size=len(data),
                       text=editable_text(data, name), notes=[str(w.message) for w in caught], origin=origin)


def editable_text(data: bytes, name: str) -> str | None:
    """The model's text for the Model tab, or None for binary or large models."""
    if len(data) > EDITABLE_LIMIT or Path(name).suffix.lower() not in TEXT_FORMATS:
        return None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return None                          # binary PLY/STL
    return text if "\x00" not in text else None


def summary(model: LoadedModel) -> str:
    m = model.mesh
    lo, hi = m.bounds()
    size = f"{model.size / 1e6:.1f} MB" if model.size >= 1e5 else f"{model.size / 1e3:.1f} kB"
    why = ("too large to edit here" if model.size > EDITABLE_LIMIT
           else "a binary file" if Path(model.name).suffix.lower() not in TEXT_FORMATS or model.text is None
           else "")
    lines = [
        f"{model.name} ({m.source_format or Path(model.name).suffix.lstrip('.')}, {size}{', ' + why if why else ''})",
        f"{m.vertex_count:,} vertices, {m.triangle_count:,} triangles",
        f"attributes: {', '.join(m.attributes())}",
        f"materials: {len(m.materials)}",
        "bounds: " + " .. ".join("(" + ", ".join(f"{v:.3g}" for v in corner) + ")" for corner in (lo, hi)),
    ]
    return "\n".join(lines)


def language_for(name: str) -> str | None:
    """The CodeMirror language of a model's text."""
    return "JSON" if Path(name).suffix.lower() in {".json", ".js", ".gltf"} else None
