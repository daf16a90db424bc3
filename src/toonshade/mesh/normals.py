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


def triangle_cross(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """(F, 3) float64 cross products (b - a) x (c - a) of the triangles: twice
    the area along the face normal. Column-wise (a third of ``np.cross``'s
    time on 1M triangles), exactly the same numbers."""
    x, y, z = np.asarray(positions, dtype=np.float64).T
    i0, i1, i2 = np.asarray(indices, dtype=np.int64).reshape(-1, 3).T
    x0, y0, z0 = x[i0], y[i0], z[i0]
    ax, ay, az = x[i1] - x0, y[i1] - y0, z[i1] - z0
    bx, by, bz = x[i2] - x0, y[i2] - y0, z[i2] - z0
    return np.stack([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx], axis=1)


def smooth_normals(positions: np.ndarray, indices: np.ndarray,
                   crease_angle: float = np.pi, welded: tuple[np.ndarray, int] | None = None) -> np.ndarray:
    """Per-corner normals (F, 3, 3), smooth across edges whose faces meet at
    less than ``crease_angle`` (radians) and split elsewhere, the way
    Blender's auto smooth splits sharp edges: the corners around a vertex
    fall into fans of faces joined through smooth edges, and each fan gets
    the area-weighted mean of its faces' normals. ``crease_angle >= pi``
    smooths every corner of a position together.

    Corners are grouped by position value, so seams in the index buffer
    (vertices split for UVs) do not show as creases. Vectorised: one sort of
    the edges and one connected-components pass over the corners.
    """
    indices = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    if len(indices) == 0:
        return np.zeros((0, 3, 3), dtype=np.float32)
    group, normals = fan_normals(positions, indices, crease_angle, welded)
    return normals[group].reshape(-1, 3, 3)


def fan_normals(positions: np.ndarray, indices: np.ndarray, crease_angle: float = np.pi,
                welded: tuple[np.ndarray, int] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The smoothing fans of :func:`smooth_normals`: ``(fan of each corner
    (3F,), unit normal of each fan (G, 3) float32)``; a fan whose faces
    cancel out (a fin) gets the normal of one of its faces."""
    positions = np.asarray(positions, dtype=np.float64)
    indices = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    f = len(indices)
    weighted = triangle_cross(positions, indices)                      # length = 2*area
    length = np.sqrt(np.einsum("ij,ij->i", weighted, weighted))[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(length > 0, weighted / length, 0.0)
    from .corners import float_bits, row_ids
    welded, n_welded = welded if welded is not None else row_ids(float_bits(positions))
    corner_vertex = welded[indices].reshape(-1)                       # (3F,)
    if crease_angle >= np.pi:
        group, n_groups = corner_vertex, n_welded
    elif crease_angle <= 0:                                            # flat: each corner its face's normal
        group, n_groups = np.arange(3 * f), 3 * f
    else:
        group, n_groups = _smooth_fans(corner_vertex, n_welded, unit, np.cos(crease_angle))
    corner_face = np.repeat(np.arange(f), 3)
    acc = np.stack([np.bincount(group, np.repeat(weighted[:, k], 3), minlength=n_groups)
                    for k in range(3)], axis=1)
    norm = np.sqrt(np.einsum("ij,ij->i", acc, acc))[:, None]
    some_face = np.zeros(n_groups, dtype=np.int64)
    some_face[group] = corner_face
    with np.errstate(invalid="ignore", divide="ignore"):
        normals = np.where(norm > 0, acc / norm, unit[some_face])
    return group, normals.astype(np.float32)


def _smooth_fans(corner_vertex: np.ndarray, n_vertices: int, unit: np.ndarray,
                 cos_limit: float) -> tuple[np.ndarray, int]:
    """Number the smoothing fans: two corners at the same vertex are in one
    fan when their faces share an edge through that vertex whose faces'
    normals are within the crease angle (``cos >= cos_limit``), and so on
    transitively. Returns ``(fan of each corner (3F,), fan count)``."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    m = len(corner_vertex)
    a = corner_vertex.astype(np.int32 if n_vertices < 2 ** 31 else np.int64)
    nxt = np.arange(m, dtype=np.int32 if m < 2 ** 31 else np.int64).reshape(-1, 3)[:, [1, 2, 0]].reshape(-1)
    b = a[nxt]                                                         # the edge's other end
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = lo.astype(np.int64) * np.int64(n_vertices) + hi
    order = np.argsort(key)
    sk = key[order]
    run = np.flatnonzero(sk[1:] == sk[:-1])
    e1, e2 = order[run], order[run + 1]                                # half-edges on one edge
    f1, f2 = e1 // 3, e2 // 3
    n1, n2 = unit[f1], unit[f2]
    cos = n1[:, 0] * n2[:, 0] + n1[:, 1] * n2[:, 1] + n1[:, 2] * n2[:, 2]
    keep = np.flatnonzero((cos >= cos_limit - 1e-9) & (f1 != f2) & (lo[e1] != hi[e1]))
    e1, e2 = e1[keep], e2[keep]
    same_dir = a[e1] == a[e2]                                          # inconsistently wound neighbours
    n1, n2 = nxt[e1], nxt[e2]
    u = np.concatenate([e1, n1])
    v = np.concatenate([np.where(same_dir, e2, n2), np.where(same_dir, n2, e2)])
    graph = coo_matrix((np.ones(len(u), dtype=np.int8), (u, v)), shape=(m, m)).tocsr()
    n, labels = connected_components(graph, directed=True, connection="weak")
    return labels.astype(np.int64), int(n)


def split_flat(positions: np.ndarray, indices: np.ndarray):
    """Un-index a mesh so every triangle has its own three vertices; returns
    (positions (3F, 3), indices (F, 3), flat normals (3F, 3), corner->old vertex)."""
    corner = np.asarray(indices, dtype=np.int64).reshape(-1)
    n = np.repeat(face_normals(positions, indices), 3, axis=0)
    new_idx = np.arange(len(corner), dtype=np.uint32).reshape(-1, 3)
    return positions[corner], new_idx, n, corner


def check_crease_angle(value, name: str) -> float:
    """A crease angle in degrees (finite, >= 0), or a ModelError naming ``name``."""
    from .errors import ModelError
    try:
        angle = float(value)
    except (TypeError, ValueError):
        angle = float("nan")
    if not (0 <= angle < float("inf")):
        raise ModelError(name, "crease_angle", f"expected an angle in degrees >= 0, got {value!r}")
    return angle


def with_smooth_normals(mesh, crease_angle_deg: float):
    """A copy of ``mesh`` whose normals are smooth across edges whose faces
    meet at less than ``crease_angle_deg`` degrees and sharp elsewhere
    (180 smooths everything, 0 gives flat shading).

    One vertex per smoothing fan, split further where UVs or colours differ;
    the other attributes, materials and per-vertex extras are carried over.
    """
    from .corners import float_bits, row_ids, weld_rows
    from .mesh import Mesh

    angle = check_crease_angle(crease_angle_deg, mesh.name or "<mesh>")
    position_id, n_positions = row_ids(float_bits(mesh.positions))
    group, fan_normal = fan_normals(mesh.positions, mesh.indices, np.radians(min(angle, 180.0)),
                                    welded=(position_id, n_positions))
    corner_vertex = mesh.indices.reshape(-1).astype(np.int64)
    # One vertex per fan (a position and the corners around it that share a
    # normal), split further where UVs or colours differ.
    present = np.zeros(len(fan_normal), dtype=bool)
    present[group] = True
    fan_of = np.cumsum(present) - 1                                   # fans numbered without gaps
    fans = fan_of[group]
    n_fans = int(present.sum())
    seams = [*(u[corner_vertex] for u in mesh.uv_layers), *([] if mesh.colors is None else [mesh.colors[corner_vertex]])]
    if seams:
        vertex, rep = weld_rows(fans, n_fans, np.concatenate([float_bits(v) for v in seams], axis=1))
    else:
        vertex = fans
        rep = np.empty(n_fans, dtype=np.int64)
        rep[vertex[::-1]] = np.arange(len(vertex) - 1, -1, -1)       # each fan's first corner
    corner_normals = fan_normal[group]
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
