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
    the area along the face normal. Column-wise, gathering the coordinates
    as stored and widening only what is gathered (``np.cross`` works through
    temporaries of every shape), exactly the same numbers."""
    p = np.asarray(positions)
    if p.dtype not in (np.float32, np.float64):
        p = p.astype(np.float64)
    i0, i1, i2 = np.asarray(indices).reshape(-1, 3).T
    u, v = [], []
    for k in range(3):
        col = p[:, k]
        c0 = col[i0].astype(np.float64)
        u.append(col[i1] - c0)
        v.append(col[i2] - c0)
    out = np.empty((len(i0), 3))
    for k, (c, d) in enumerate(((1, 2), (2, 0), (0, 1))):             # out_k = u_c v_d - u_d v_c
        out[:, k] = u[c] * v[d] - u[d] * v[c]
    return out


def smooth_normals(positions: np.ndarray, indices: np.ndarray,
                   crease_angle: float = np.pi, welded: tuple[np.ndarray, int] | None = None) -> np.ndarray:
    """Per-corner normals (F, 3, 3), smooth across edges whose faces meet at
    less than ``crease_angle`` (radians) and split elsewhere, the way
    Blender's auto smooth splits sharp edges: the corners around a vertex
    fall into fans of faces joined through smooth edges, and each fan gets
    the area-weighted mean of its faces' normals. ``crease_angle >= pi``
    smooths every corner of a position together.

    Corners are grouped by position value, so seams in the index buffer
    (vertices split for UVs) do not show as creases. Vectorised: one sort of the edges,
    and a connected-components pass over the corners of the vertices that
    touch a sharp edge (:func:`_smooth_fans`).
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
    cancel out (a fin) gets the normal of one of its faces. ``welded``:
    the positions already numbered by value (:func:`~toonshade.mesh.corners.value_ids`).

    Below 180 degrees the fans are numbered in the order of their first
    corner."""
    positions = np.asarray(positions)
    indices = np.asarray(indices).reshape(-1, 3)
    f = len(indices)
    cx, cy, cz = triangle_cross(positions, indices).T                 # length = 2*area
    length = np.sqrt(cx * cx + cy * cy + cz * cz)
    with np.errstate(invalid="ignore", divide="ignore"):
        inv = np.where(length > 0, 1.0 / length, 0.0)
    unit = (cx * inv, cy * inv, cz * inv)
    if crease_angle <= 0:                                              # flat: each corner its face's normal
        group, n_groups = np.arange(3 * f), 3 * f
    else:
        from .corners import value_ids
        welded, n_welded = welded if welded is not None else value_ids(positions)
        corner_vertex = welded[indices]                               # (F, 3)
        if crease_angle >= np.pi:
            group, n_groups = corner_vertex.reshape(-1), n_welded
        else:
            group, n_groups = _smooth_fans(corner_vertex, n_welded, unit, np.cos(crease_angle))
    by_corner = group.reshape(-1, 3)
    acc = np.zeros((n_groups, 3))
    for k, c in enumerate((cx, cy, cz)):
        for j in range(3):
            acc[:, k] += np.bincount(by_corner[:, j], c, minlength=n_groups)
    norm = np.sqrt(np.einsum("ij,ij->i", acc, acc))
    bad = np.flatnonzero(~(norm > 0))
    with np.errstate(invalid="ignore", divide="ignore"):
        normals = (acc / norm[:, None]).astype(np.float32)
    if len(bad):                                                       # fins, unused fans: a face's normal
        some_face = np.zeros(n_groups, dtype=np.int64)
        some_face[group] = np.repeat(np.arange(f), 3)
        face = some_face[bad]
        normals[bad] = np.stack([u[face] for u in unit], axis=1)
    return group, normals


#: bits that an edge key and a half-edge number may fill together to be sorted as one int64
_PACK_BITS = 63
#: an edge of up to this many faces joins any two of them within the crease angle
ALL_PAIRS_FACES = 8


def _smooth_fans(corner_vertex: np.ndarray, n_vertices: int, unit: tuple, cos_limit: float) -> tuple[np.ndarray, int]:
    """Number the smoothing fans: two corners at the same vertex are in one
    fan when their faces share an edge through that vertex whose faces'
    normals are within the crease angle (``cos >= cos_limit``), and so on
    transitively (on an edge of more than two faces, any two of them). As
    in Blender, a vertex all of whose edges are
    smooth edges of two faces is one fan (found without a graph: most
    vertices of most meshes, and a "bowtie" vertex where two smooth cones
    touch); only the corners at vertices on a crease, a boundary or a
    non-manifold edge go through a connected-components pass. Returns ``(fan of each corner (3F,) numbered
    in the order of each fan's first corner, fan count)``.

    The half-edges are matched by one sort of ``edge key << b | half-edge``
    (a plain SIMD sort, much faster than an argsort) where that fits in
    64 bits, else by an argsort."""
    f = len(corner_vertex)
    m = 3 * f
    small = n_vertices < 2 ** 31 and m < 2 ** 31
    itype = np.int32 if small else np.int64
    a = corner_vertex.astype(itype, copy=False)
    b = a[:, [1, 2, 0]]                                                # half-edge h = 3*face + k runs a[h] -> b[h]
    a, b = a.reshape(-1), b.reshape(-1)
    key = np.minimum(a, b).astype(np.int64) * np.int64(n_vertices) + np.maximum(a, b)
    shift = max(1, (m - 1).bit_length())
    if (max(n_vertices, 1) ** 2).bit_length() + shift <= _PACK_BITS:
        key <<= shift
        key |= np.arange(m, dtype=np.int64)
        key.sort()
        order = (key & ((1 << shift) - 1)).astype(itype)
        key >>= shift
        sk = key
    else:
        order = np.argsort(key, kind="stable").astype(itype, copy=False)
        sk = key[order]
    # Pairs of half-edges on one edge: next to each other in the sort, and
    # on an edge of 3 to ALL_PAIRS_FACES faces (rare) every pair, whatever
    # the sort's order; past that (a hostile file: one triangle 10,000 times)
    # the neighbours only, so that the pairs stay within 3F * ALL_PAIRS_FACES.
    pairs = [np.flatnonzero(sk[1:] == sk[:-1])]                       # pairs[g - 1]: g apart in the sort
    for gap in range(2, ALL_PAIRS_FACES):
        far = np.flatnonzero(sk[gap:] == sk[:-gap])
        if not len(far):
            break
        pairs.append(far)
    e1 = np.concatenate([order[p] for p in pairs])
    e2 = np.concatenate([order[p + g] for g, p in enumerate(pairs, 1)])
    f1, f2 = e1 // 3, e2 // 3
    ux, uy, uz = unit
    cos = ux[f1] * ux[f2]
    cos += uy[f1] * uy[f2]
    cos += uz[f1] * uz[f2]
    keep = (cos >= cos_limit - 1e-9) & (f1 != f2) & (a[e1] != b[e1])
    e1, e2 = e1[keep], e2[keep]
    rough = np.ones(m, dtype=bool)                                     # half-edges not on a smooth edge
    rough[e1] = False
    rough[e2] = False
    if len(pairs) > 1:                                                 # edges of 3+ faces go through the graph
        for g in range(3):
            rough[order[pairs[1] + g]] = True
    sharp_vertex = np.zeros(n_vertices, dtype=bool)
    sharp_vertex[a[rough]] = True
    sharp_vertex[b[rough]] = True
    corners = np.arange(m, dtype=itype)
    # The first corner of each vertex (scattered in reverse: the lowest wins).
    first = np.empty(n_vertices, dtype=itype)
    first[a[::-1]] = corners[::-1]
    label = first[a]
    hard = np.flatnonzero(sharp_vertex[a]).astype(itype)               # corners needing the graph
    if len(hard):
        # Each smooth edge links, at each of its ends that is a hard
        # vertex, the corner there in one face with the corner there in
        # the other (inconsistently wound neighbours included).
        at_start, at_end = sharp_vertex[a[e1]], sharp_vertex[b[e1]]
        near = np.flatnonzero(at_start | at_end)                       # the smooth edges that matter here
        e1, e2, at_start, at_end = e1[near], e2[near], at_start[near], at_end[near]
        same_dir = a[e1] == a[e2]
        n1 = e1 - e1 % 3 + (e1 % 3 + 1) % 3
        n2 = e2 - e2 % 3 + (e2 % 3 + 1) % 3
        u = np.concatenate([e1[at_start], n1[at_end]])
        v = np.concatenate([np.where(same_dir, e2, n2)[at_start], np.where(same_dir, n2, e2)[at_end]])
        local = np.full(m, -1, dtype=itype)
        local[hard] = np.arange(len(hard), dtype=itype)
        # ``hard`` is increasing: the lowest node of a component is its first corner.
        label[hard] = hard[lowest_in_component(len(hard), local[u], local[v])]
    present = np.zeros(m, dtype=bool)
    present[label] = True
    number = np.cumsum(present, dtype=itype)
    number -= 1
    return number[label], int(number[-1]) + 1


def lowest_in_component(n: int, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """For a graph of ``n`` nodes and links ``u[i] - v[i]``, the lowest node
    of each node's connected component (n,). Union by hooking each link's
    higher root under its lower one, then pointer jumping, repeated over the
    links not yet inside one component: a few rounds for the small fans of
    :func:`_smooth_fans`, with no graph library."""
    label = np.arange(n, dtype=u.dtype if len(u) else np.int64)
    while len(u):
        lu, lv = label[u], label[v]
        open_ = lu != lv
        if not open_.any():
            break
        u, v, lu, lv = u[open_], v[open_], lu[open_], lv[open_]
        np.minimum.at(label, np.maximum(lu, lv), np.minimum(lu, lv))
        while True:                                                    # every node straight to its root
            up = label[label]
            if np.array_equal(up, label):
                break
            label = up
    return label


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


#: averaging steps of the smooth normals over each fan's neighbours (never across
#: a crease): a scan's normals carry the noise of its surface, and a few steps let
#: tone bands follow the shape instead (the bunny's blotches and holes)
RELAX_STEPS = 4
#: a file's normals are its faces' own when at least this share of the corners
#: (of faces with an area) holds its face's normal to within FACET_COS
FACETED_SHARE = 0.99
FACET_COS = 0.9999


def faceted(mesh) -> bool:
    """Whether the mesh's normals are its faces' own (a faceted export: flat
    shading stored per corner), so they say nothing of how smooth the surface is."""
    if mesh.normals is None or mesh.triangle_count == 0:
        return False
    idx = np.asarray(mesh.indices, dtype=np.int64).reshape(-1, 3)
    unit = face_normals(mesh.positions, idx)
    solid = unit.any(axis=1)                                              # faces with an area
    if not solid.any():
        return False
    unit = unit[solid].astype(np.float64)
    n = np.asarray(mesh.normals, np.float64)[idx[solid]]                  # (S, 3, 3)
    n /= np.maximum(np.linalg.norm(n, axis=2, keepdims=True), 1e-30)
    return float((np.einsum("fcj,fj->fc", n, unit) >= FACET_COS).mean()) >= FACETED_SHARE


def relax(group: np.ndarray, normals: np.ndarray, positions: np.ndarray, indices: np.ndarray,
          steps: int | None = None) -> np.ndarray:
    """Fan normals averaged ``steps`` times (:data:`RELAX_STEPS` unless
    given) through their faces: each face takes the mean of its corners'
    fan normals, each fan the mean of its faces' weighted by the corner's
    angle (so a quad's split into triangles does not tilt it). A face's
    corners on one side of a crease are fans of that side, so no step
    crosses one. numpy alone (a still imports no SciPy). Unit float32."""
    steps = RELAX_STEPS if steps is None else steps
    n = len(normals)
    if steps <= 0 or n == 0:
        return normals
    g = group.reshape(-1, 3)
    f = len(g)
    pos = np.asarray(positions, np.float32)
    idx = np.asarray(indices, np.int64).reshape(-1, 3)
    p0, p1, p2 = pos[idx[:, 0]], pos[idx[:, 1]], pos[idx[:, 2]]
    ea, eb, ec = p1 - p0, p2 - p1, p0 - p2                                  # the three edges, once
    la, lb, lc = (np.sqrt(np.einsum("ij,ij->i", e, e)) for e in (ea, eb, ec))
    cos = np.empty((f, 3), np.float32)                                      # each corner's, between its two edges
    for k, (u, v, lu, lv) in enumerate(((ea, ec, la, lc), (eb, ea, lb, la), (ec, eb, lc, lb))):
        cos[:, k] = -np.einsum("ij,ij->i", u, v) / np.maximum(lu * lv, 1e-30)
    weight = np.arccos(np.clip(cos, -1.0, 1.0, out=cos), out=cos).astype(np.float64)   # (F, 3) corner angles
    slots = [np.ascontiguousarray(g[:, j], dtype=np.intp) for j in range(3)]
    cols = [np.ascontiguousarray(normals[:, k], dtype=np.float64) for k in range(3)]   # by column: 1-D takes
    for _ in range(steps):
        acc = []
        for c in cols:
            face = c.take(slots[0]) + c.take(slots[1]) + c.take(slots[2])   # each face's corners' sum
            acc.append(sum(np.bincount(slots[j], weight[:, j] * face, minlength=n) for j in range(3)))
        length = np.sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2])
        keep = length > 0                                                   # fins: a normal that cancels keeps its own
        inv = np.where(keep, 1.0 / np.where(keep, length, 1.0), 0.0)
        cols = [np.where(keep, a * inv, c) for a, c in zip(acc, cols)]
    return np.stack(cols, axis=1).astype(np.float32)


def with_smooth_normals(mesh, crease_angle_deg: float):
    """A copy of ``mesh`` whose normals are smooth across edges whose faces
    meet at less than ``crease_angle_deg`` degrees and sharp elsewhere
    (180 smooths everything, 0 gives flat shading).

    One vertex per smoothing fan, split further where UVs or colours differ;
    the other attributes, materials and per-vertex extras are carried over.
    """
    from .corners import float_bits, weld_rows
    from .mesh import Mesh

    angle = check_crease_angle(crease_angle_deg, mesh.name or "<mesh>")
    group, fan_normal = fan_normals(mesh.positions, mesh.indices, np.radians(min(angle, 180.0)))
    if angle > 0:
        fan_normal = relax(group, fan_normal, mesh.positions, mesh.indices)
    corner_vertex = mesh.indices.reshape(-1).astype(np.int64)
    # One vertex per fan (a position and the corners around it that share a
    # normal), split further where UVs or colours differ.
    present = np.zeros(len(fan_normal), dtype=bool)
    present[group] = True
    if present.all():
        fans, n_fans = group, len(fan_normal)
    else:                                                             # fans numbered without gaps
        fans, n_fans = (np.cumsum(present) - 1)[group], int(present.sum())
    seams = [*(u[corner_vertex] for u in mesh.uv_layers), *([] if mesh.colors is None else [mesh.colors[corner_vertex]])]
    if seams:
        vertex, rep = weld_rows(fans, n_fans, np.concatenate([float_bits(v) for v in seams], axis=1))
    else:
        vertex = fans
        rep = np.empty(n_fans, dtype=np.int64)
        rep[vertex[::-1]] = np.arange(len(vertex) - 1, -1, -1)       # each fan's first corner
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
        normals=fan_normal[group[rep]],
        uv_layers=[u[source] for u in mesh.uv_layers],
        colors=None if mesh.colors is None else mesh.colors[source],
        material_ids=mesh.material_ids,
        materials=mesh.materials,
        name=mesh.name,
        source_format=mesh.source_format,
        extras=extras,
    )
