"""Face normals, flat shading and smooth normals with a crease angle."""
from __future__ import annotations

import numpy as np


def face_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """(F, 3) unit normals; degenerate triangles get (0, 0, 0) like three.js."""
    tri = positions[indices].astype(np.float64)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = np.where(length > 0, n / length, 0.0)
    return n.astype(np.float32)


def smooth_normals(positions: np.ndarray, indices: np.ndarray,
                   crease_angle: float = np.pi) -> np.ndarray:
    """Per-corner normals (F, 3, 3): area-weighted average of the faces around
    each position whose normal is within ``crease_angle`` (radians) of the
    corner's own face normal. ``crease_angle = pi`` smooths everything.

    Corners are grouped by position value, so seams in the index buffer
    (vertices split for UVs) do not show as creases.
    """
    positions = np.asarray(positions, dtype=np.float64)
    indices = np.asarray(indices, dtype=np.int64)
    f = len(indices)
    if f == 0:
        return np.zeros((0, 3, 3), dtype=np.float32)
    tri = positions[indices]
    weighted = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])   # length = 2*area
    length = np.linalg.norm(weighted, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(length > 0, weighted / length, 0.0)
    # weld by position value
    _, welded = np.unique(positions, axis=0, return_inverse=True)
    welded = welded.reshape(-1)[indices].reshape(-1)                   # (F*3,)
    corner_face = np.repeat(np.arange(f), 3)
    if crease_angle >= np.pi:
        acc = np.zeros((welded.max() + 1, 3))
        np.add.at(acc, welded, weighted[corner_face])
        out = acc[welded]
    else:
        # For each corner, sum the weighted normals of faces sharing its
        # position whose unit normal is within the crease angle of its own.
        cos_limit = np.cos(crease_angle)
        order = np.argsort(welded, kind="stable")
        sorted_key = welded[order]
        starts = np.flatnonzero(np.r_[True, sorted_key[1:] != sorted_key[:-1]])
        counts = np.diff(np.r_[starts, len(sorted_key)])
        out = np.zeros((f * 3, 3))
        # groups are small (vertex valence); loop over distinct valences
        for valence in np.unique(counts):
            g = starts[counts == valence]
            members = order[g[:, None] + np.arange(valence)]            # (G, k) corner ids
            faces = corner_face[members]                                # (G, k)
            un = unit[faces]                                            # (G, k, 3)
            wn = weighted[faces]
            cos = np.einsum("gid,gjd->gij", un, un)                     # (G, k, k)
            mask = cos >= cos_limit - 1e-9
            summed = np.einsum("gij,gjd->gid", mask.astype(np.float64), wn)
            out[members.reshape(-1)] = summed.reshape(-1, 3)
    norm = np.linalg.norm(out, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(norm > 0, out / norm, 0.0)
    return out.reshape(f, 3, 3).astype(np.float32)


def split_flat(positions: np.ndarray, indices: np.ndarray):
    """Un-index a mesh so every triangle has its own three vertices; returns
    (positions (3F, 3), indices (F, 3), flat normals (3F, 3), corner->old vertex)."""
    corner = np.asarray(indices, dtype=np.int64).reshape(-1)
    n = np.repeat(face_normals(positions, indices), 3, axis=0)
    new_idx = np.arange(len(corner), dtype=np.uint32).reshape(-1, 3)
    return positions[corner], new_idx, n, corner
