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
    from .corners import float_bits, row_ids
    welded, _ = row_ids(float_bits(positions))
    welded = welded[indices].reshape(-1)                               # (F*3,)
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
        # where the faces around a corner cancel out (a fin), keep its face normal
        out = np.where(norm > 0, out / norm, unit[corner_face])
    return out.reshape(f, 3, 3).astype(np.float32)


def split_flat(positions: np.ndarray, indices: np.ndarray):
    """Un-index a mesh so every triangle has its own three vertices; returns
    (positions (3F, 3), indices (F, 3), flat normals (3F, 3), corner->old vertex)."""
    corner = np.asarray(indices, dtype=np.int64).reshape(-1)
    n = np.repeat(face_normals(positions, indices), 3, axis=0)
    new_idx = np.arange(len(corner), dtype=np.uint32).reshape(-1, 3)
    return positions[corner], new_idx, n, corner


def with_smooth_normals(mesh, crease_angle_deg: float):
    """A copy of ``mesh`` whose normals are smooth across edges whose faces
    meet at less than ``crease_angle_deg`` degrees and sharp elsewhere
    (180 smooths everything, 0 gives flat shading).

    Vertices are split (or welded) where corners' new normals differ; the
    other attributes, materials and per-vertex extras are carried over.
    """
    from .corners import float_bits, row_ids, weld_rows
    from .errors import ModelError
    from .mesh import Mesh

    angle = float(crease_angle_deg)
    if not np.isfinite(angle) or angle < 0:
        raise ModelError(mesh.name or "<mesh>", "crease_angle",
                         f"expected an angle in degrees >= 0, got {crease_angle_deg!r}")
    corner_normals = smooth_normals(mesh.positions, mesh.indices, np.radians(min(angle, 180.0)))
    corner_normals = corner_normals.reshape(-1, 3)
    corner_vertex = mesh.indices.reshape(-1).astype(np.int64)
    # Corners become one vertex where position, UVs, colour and the new
    # normal are equal. Equal normals are bit-identical (same sums in the same
    # order), so bit patterns serve as exact integer keys.
    position_id, n_positions = row_ids(float_bits(mesh.positions))
    other = np.concatenate([float_bits(v) for v in [corner_normals, *(u[corner_vertex] for u in mesh.uv_layers),
                            *([] if mesh.colors is None else [mesh.colors[corner_vertex]])]], axis=1)
    vertex, rep = weld_rows(position_id[corner_vertex], n_positions, other)
    source = corner_vertex[rep]
    old_count = mesh.vertex_count

    def per_vertex(value):
        if isinstance(value, np.ndarray) and value.ndim >= 1 and len(value) == old_count:
            return value[source]
        return value

    extras = {}
    for key, value in mesh.extras.items():
        if key == "morph_targets":
            value = [dict(t, positions=per_vertex(t.get("positions"))) for t in value]
        extras[key] = per_vertex(value)
    return Mesh(
        positions=mesh.positions[source],
        indices=vertex.reshape(-1, 3),
        normals=corner_normals[rep],
        uv_layers=[u[source] for u in mesh.uv_layers],
        colors=None if mesh.colors is None else mesh.colors[source],
        material_ids=mesh.material_ids,
        materials=mesh.materials,
        name=mesh.name,
        source_format=mesh.source_format,
        extras=extras,
    )
