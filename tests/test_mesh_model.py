"""The Mesh dataclass: shapes, dtypes, bounds and their cache."""
import numpy as np

from toonshade import Mesh


def _tri(offset=0.0):
    return np.array([[0, 0, 0], [1, 0, 0], [0, 2, 0]], dtype=np.float64) + offset


def test_arrays_are_normalised():
    m = Mesh(positions=_tri(), indices=[[0, 1, 2]])
    assert m.positions.dtype == np.float32 and m.indices.dtype == np.uint32
    assert m.material_ids.tolist() == [0]
    assert m.vertex_count == 3 and m.triangle_count == 1
    assert m.attributes() == ["position"]


def test_bounds_ignore_unused_vertices():
    pos = np.vstack([_tri(), [[100, 100, 100]]])
    m = Mesh(positions=pos, indices=[[0, 1, 2]])
    lo, hi = m.bounds()
    assert lo.tolist() == [0, 0, 0] and hi.tolist() == [1, 2, 0]


def test_bounds_follow_replaced_geometry():
    m = Mesh(positions=_tri(), indices=[[0, 1, 2]])
    centre, radius = m.bounding_sphere()
    assert np.allclose(centre, [0.5, 1.0, 0.0])
    m.positions = _tri(10.0).astype(np.float32)       # a new array: the cache notices
    centre2, _ = m.bounding_sphere()
    assert np.allclose(centre2, [10.5, 11.0, 10.0])
    # callers get copies: changing them does not change the cache
    centre2[:] = 0
    assert np.allclose(m.bounding_sphere()[0], [10.5, 11.0, 10.0])


def test_empty_mesh_has_unit_sphere():
    m = Mesh(positions=np.zeros((0, 3)), indices=np.zeros((0, 3)))
    assert m.bounding_sphere()[1] == 1.0
    assert m.bounds().shape == (2, 3)


def test_every_error_has_its_root_in_toonshade_errors():
    import toonshade
    from toonshade.errors import ToonshadeError
    from toonshade.gl.errors import ShaderError
    from toonshade.render import RenderError
    from toonshade.styles import StyleError
    assert toonshade.ToonshadeError is ToonshadeError and ToonshadeError.__module__ == "toonshade.errors"
    for error in (toonshade.ModelError, ShaderError, RenderError, StyleError):
        assert issubclass(error, ToonshadeError)
