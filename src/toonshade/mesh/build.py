"""Helpers the non-three.js readers share: triangulating polygons in file
order, checking indices and coordinates, and splitting corners into the
per-vertex layout of :class:`~toonshade.mesh.mesh.Mesh`."""
from __future__ import annotations

import numpy as np

from .errors import ModelError
from .normals import face_normals


def triangulate(lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of polygons given by their corner counts, in file order.

    Returns ``(corners, polygon)``: ``corners`` (T, 3) indexes the flat corner
    list (polygon after polygon); ``polygon`` (T,) says which polygon each
    triangle came from. A quad a,b,c,d becomes (a,b,d) then (b,c,d) (as
    three.js does); larger polygons become a fan around their first corner.
    Polygons with fewer than 3 corners must be refused by the caller.
    """
    lengths = np.asarray(lengths, dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]) if len(lengths) else np.zeros(0, np.int64)
    counts = lengths - 2                                   # triangles per polygon
    polygon = np.repeat(np.arange(len(lengths)), counts)
    # k: index of the triangle inside its polygon
    first = np.concatenate([[0], np.cumsum(counts)[:-1]]) if len(counts) else np.zeros(0, np.int64)
    k = np.arange(len(polygon)) - np.repeat(first, counts)
    s = starts[polygon]
    corners = np.stack([s, s + k + 1, s + k + 2], axis=1)   # fan
    quad = lengths[polygon] == 4
    # quads: (a, b, d) then (b, c, d)
    corners[quad & (k == 0)] = (s[quad & (k == 0)][:, None] + np.array([0, 1, 3]))
    corners[quad & (k == 1)] = (s[quad & (k == 1)][:, None] + np.array([1, 2, 3]))
    return corners, polygon


def check_finite(source: str, array: np.ndarray, what: str, place_of=None) -> None:
    """Refuse NaN/inf values and values float32 cannot hold, naming the first offending record."""
    for bad, problem in ((~np.isfinite(array), "non-finite {what} coordinate"),
                         (np.abs(array) > np.finfo(np.float32).max, "{what} coordinate too large for float32")):
        if bad.any():
            row = int(np.flatnonzero(bad.reshape(len(array), -1).any(axis=1))[0])
            value = array.reshape(len(array), -1)[row]
            place = place_of(row) if place_of else f"{what}[{row}]"
            raise ModelError(source, place, f"{problem.format(what=what)} ({', '.join(f'{x:g}' for x in value)})")


def check_indices(source: str, faces: np.ndarray, count: int, place_of=None) -> None:
    """Refuse indices outside 0..count-1, naming the first offending face."""
    faces = np.asarray(faces)
    if faces.size == 0:
        return
    bad = (faces < 0) | (faces >= count)
    if bad.any():
        row = int(np.flatnonzero(bad.any(axis=1))[0])
        value = int(faces[row][bad[row]][0])
        place = place_of(row) if place_of else f"face {row}"
        raise ModelError(source, place, f"vertex index {value} out of range ({count} vertices)")


def corner_mesh_arrays(positions: np.ndarray, faces: np.ndarray,
                       normals: np.ndarray | None = None,
                       uvs: np.ndarray | None = None,
                       colors: np.ndarray | None = None, *, defer_normals: bool = False) -> dict:
    """Per-vertex arrays for a mesh whose attributes are all per position.

    With ``normals`` the layout stays as it is. Without, every triangle gets
    its own three vertices carrying its flat face normal (how a faceted file
    looks) and the other attributes follow their position; or, with
    ``defer_normals``, the layout stays and ``normals`` is None, for
    :func:`~toonshade.mesh.load.load` to give it the normals it was asked
    for (smoothing needs no split first; :func:`flat_layout` is the split).
    """
    if normals is not None or defer_normals:
        return dict(positions=positions, indices=faces, normals=normals,
                    uv_layers=[uvs] if uvs is not None else [], colors=colors,
                    normals_from_file=normals is not None)
    return flat_arrays(positions, faces, [uvs] if uvs is not None else [], colors)


def flat_arrays(positions, faces, uv_layers, colors) -> dict:
    """Mesh arrays with three vertices per triangle carrying its face normal (a faceted look);
    the uv layers and colours, per position, follow their corners."""
    corner = np.asarray(faces, dtype=np.int64).reshape(-1)
    flat = np.repeat(face_normals(positions, faces), 3, axis=0)
    return dict(positions=positions[corner],
                indices=np.arange(len(corner), dtype=np.uint32).reshape(-1, 3),
                normals=flat,
                uv_layers=[u[corner] for u in uv_layers],
                colors=colors[corner] if colors is not None else None,
                normals_from_file=False)


def flat_layout(mesh):
    """``mesh`` (without normals) with three vertices per triangle carrying its
    face normal: what :func:`corner_mesh_arrays` gives a file without normals."""
    from dataclasses import replace
    return replace(mesh, **flat_arrays(mesh.positions, mesh.indices, mesh.uv_layers, mesh.colors))


def color_to_unit(values: np.ndarray) -> np.ndarray:
    """Vertex colours as float RGB in 0..1 (from uint8 or float data)."""
    values = np.asarray(values)
    if values.ndim != 2 or values.shape[1] < 3:
        raise ValueError("colours need 3 or 4 channels")
    rgb = values[:, :3]
    if np.issubdtype(rgb.dtype, np.integer):
        return rgb.astype(np.float32) / 255.0
    rgb = rgb.astype(np.float32)
    return np.clip(rgb / 255.0 if rgb.max(initial=0) > 1.0 else rgb, 0.0, 1.0)


def decode_image(name: str, place: str, label: str, data: bytes) -> np.ndarray:
    """A texture's encoded bytes (PNG, JPEG...) as (H, W, 4) uint8, its size checked from the
    header before the pixels are decoded; a ModelError naming the file and the place."""
    import io

    from PIL import Image, UnidentifiedImageError

    from .errors import ModelError
    try:
        with Image.open(io.BytesIO(data)) as image:
            return image_to_rgba(image)
    except (UnidentifiedImageError, OSError, ValueError, Image.DecompressionBombError) as exc:
        raise ModelError(name, place, f"texture {label} cannot be read: {exc}") from None


def image_to_rgba(image) -> np.ndarray | None:
    """A PIL image (or array) as an (H, W, 4) uint8 array."""
    if image is None:
        return None
    if isinstance(image, np.ndarray):
        arr = image
    else:
        from .limits import check_texture
        check_texture(image.size)                   # from the header, before the pixels are decoded
        arr = np.asarray(image.convert("RGBA"))
    if arr.ndim == 2:
        arr = np.stack([arr] * 3 + [np.full_like(arr, 255)], axis=-1)
    if arr.shape[2] == 3:
        arr = np.concatenate([arr, np.full(arr.shape[:2] + (1,), 255, arr.dtype)], axis=2)
    return np.ascontiguousarray(arr, dtype=np.uint8)
