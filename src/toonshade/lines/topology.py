"""What the line engine needs from a mesh that does not depend on the view.

Computed once per Mesh (and crease angle) and cached, like the GPU buffers of
:class:`toonshade.gl.meshbuffers.MeshCache`: a mesh is recognised by identity
and the identity and shape of its position and index arrays (replace an
array after changing geometry, or call :func:`forget`).

* **Welded vertices**: corners are one vertex where their positions are equal
  (to 2^-22 of the bounding box's diagonal), so vertices split for UVs, colours or normals do not count as
  edges of the surface (:func:`toonshade.mesh.corners.row_ids`).
* **Edges**: every pair of welded vertices joined by a triangle side, with the
  triangles on it (``edge_faces``, -1 where there is none: a boundary) and the
  angle between their normals (``dihedral``, radians; NaN on boundaries).
  Edges with three or more faces (non-manifold) keep their first two.
* **Kinds of static line**: ``crease`` (dihedral above the crease angle),
  ``boundary`` (one face, unless it lies on other open edges with faces
  meeting it smoothly: a crack or a T-junction, :func:`_cracks`; those are
  drawn where they make the outline), ``border`` (faces of different ``material_ids``);
  each edge gets at most one, in that priority: boundary, border, crease.
* **Smoothing fans** for the contour: the corners around a welded vertex fall
  into fans of faces joined through edges sharper than the crease angle
  (Blender's auto smooth, :func:`toonshade.mesh.normals.fan_normals`), each
  with the area-weighted normal of its faces. The contour is interpolated from
  these normals, so it runs smoothly over smooth parts and stops at creases;
  across an edge whose two sides have different normals (``edge_smooth``
  False) the flat-shaded *face contour* is drawn instead.
"""
from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np

from ..camera import column_bounds

from ..mesh.corners import float_bits, row_ids
from ..mesh.normals import fan_normals, triangle_cross

#: Line kinds, in the order of their codes (``Segments.kind``, ``Stroke.kind``).
KINDS = ("contour", "crease", "boundary", "border")
CONTOUR, CREASE, BOUNDARY, BORDER = range(4)


@dataclass(eq=False)
class Topology:
    """The view-independent line data of one mesh at one crease angle (see the module)."""

    crease_angle: float                 # degrees
    positions: np.ndarray               # (Vw, 3) float64, welded vertices, model space
    welded: np.ndarray                  # (V,) int64: welded vertex of each mesh vertex
    corners: np.ndarray                 # (F, 3) int64: welded vertex of each triangle corner
    face_normals: np.ndarray            # (F, 3) float64 unit (0 for degenerate triangles)
    face_d: np.ndarray                  # (F,) n_f . p on the face plane
    edge_vertices: np.ndarray           # (E, 2) int64 welded vertices, low first
    edge_faces: np.ndarray              # (E, 2) int64, -1 where missing
    face_edges: np.ndarray              # (F, 3) int64: edge of side k (corner k -> k+1)
    dihedral: np.ndarray                # (E,) radians between face normals, NaN on boundaries
    edge_smooth: np.ndarray             # (E,) bool: both faces have the same corner normals at both ends
    static_edges: np.ndarray            # (K,) edge ids with a static kind
    static_kind: np.ndarray             # (K,) int8: CREASE, BOUNDARY or BORDER
    fan_of_corner: np.ndarray           # (F, 3) int64
    fan_normals: np.ndarray             # (Nf, 3) float64 unit
    fan_d: np.ndarray                   # (Nf,) n . p of each fan's vertex
    sharp_edges: np.ndarray             # (S,) ids of two-faced edges that are not smooth
    sharp_fans: np.ndarray              # (S, 2, 2): fan of face side s (edge_faces order) at edge end j
    sharp_half: np.ndarray              # (S, 2): half-edge 3f + k of each side's face on the edge
    material_ids: np.ndarray            # (F,) int32
    solid: np.ndarray | None = None     # (F,) bool: the face has an area (a normal)
    cracks: np.ndarray | None = None    # (C,) open edges that are no boundary as they lie on others (:func:`_cracks`), one side each
    centre: np.ndarray | None = None    # (3,) the centre of the bounding box
    #: the rest pose's topology, for a pose's (:func:`_posed_angle`): the same edges, fans and
    #: welded vertices, so what depends on them alone is the rest's
    rest: Topology | None = None

    @property
    def vertex_count(self) -> int:
        return len(self.positions)

    @property
    def edge_count(self) -> int:
        return len(self.edge_vertices)

    @property
    def face_count(self) -> int:
        return len(self.corners)

    def kind_counts(self) -> dict[str, int]:
        """How many edges carry each static kind (for tests and `info`)."""
        return {KINDS[k]: int((self.static_kind == k).sum()) for k in (CREASE, BOUNDARY, BORDER)}


@dataclass(eq=False)
class _Base:
    """Edges and welding: independent of the crease angle."""

    positions: np.ndarray
    welded: np.ndarray
    corners: np.ndarray
    face_normals: np.ndarray
    face_d: np.ndarray
    edge_vertices: np.ndarray
    edge_faces: np.ndarray
    edge_half: np.ndarray               # (E, 2) half-edge 3f + k of each of edge_faces on the edge, -1 missing
    face_edges: np.ndarray
    dihedral: np.ndarray
    border: np.ndarray
    material_ids: np.ndarray
    rep: np.ndarray                     # (Vw,) a mesh vertex of each welded vertex
    double_area: np.ndarray             # (F,) twice each face's area


#: vertices closer than this share of the bounding box's diagonal (per axis) are one
WELD_TOLERANCE = 2.0 ** -22


def _extent(pos: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The bounding box's corners and its diagonal: the model's size, which the tolerances are shares of."""
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    return lo, hi, float(np.sqrt(((hi - lo) ** 2).sum()))


def _weld_keys(pos: np.ndarray) -> np.ndarray:
    """Integer keys (n, 3) equal for positions equal up to :data:`WELD_TOLERANCE`
    of the model's size (a seam written with sin(2 pi) = -2e-16 instead of 0
    is no boundary); bit patterns where the grid would be too fine."""
    lo, hi, diag = _extent(pos)
    if not np.isfinite(diag) or diag == 0.0:
        return float_bits(pos)
    step = diag * WELD_TOLERANCE
    return np.rint((pos - lo) / step).astype(np.int64)


def _base(mesh) -> _Base:
    pos = np.asarray(mesh.positions, dtype=np.float64)
    idx = np.asarray(mesh.indices, dtype=np.int64).reshape(-1, 3)
    f = len(idx)
    if len(pos):
        welded, vw = row_ids(_weld_keys(pos))
    else:
        welded, vw = np.zeros(0, np.int64), 0
    rep = np.zeros(vw, np.int64)
    rep[welded] = np.arange(len(welded))
    wpos = pos[rep]
    corners = welded[idx] if f else np.zeros((0, 3), np.int64)
    cross = triangle_cross(wpos, corners) if f else np.zeros((0, 3))
    length = np.sqrt(np.einsum("ij,ij->i", cross, cross))           # (degenerate faces: no edges of theirs)

    # half-edges: side k of face i runs corner k -> corner k+1
    a = corners.reshape(-1)
    b = corners[:, [1, 2, 0]].reshape(-1)
    m = len(a)
    width = max(vw, 1)
    key = np.minimum(a, b) * np.int64(width) + np.maximum(a, b)
    # the first two faces of each edge, in face order; degenerate faces (no
    # area) do not count (a UV sphere's pole: they made its ring non-manifold)
    half_flat = np.repeat(length == 0, 3)
    shift = max(1, (m - 1).bit_length())
    if (2 * width * width).bit_length() + shift <= 63:
        # one plain sort of (edge, degenerate, half-edge) packed in an int64
        # gives the edges, and each edge's half-edges in order
        packed = ((key * 2 + half_flat) << shift) | np.arange(m, dtype=np.int64)
        packed.sort()
        order = packed & ((1 << shift) - 1)
        sorted_key = packed >> (shift + 1)
        first = np.empty(m, dtype=bool)
        first[:1] = True
        np.not_equal(sorted_key[1:], sorted_key[:-1], out=first[1:])
        start = np.flatnonzero(first)
        uniq = sorted_key[start]
        inverse = np.empty(m, dtype=np.int64)
        inverse[order] = np.cumsum(first) - 1
    else:
        uniq, inverse = np.unique(key, return_inverse=True)
        inverse = inverse.reshape(-1)
        order = np.lexsort((half_flat, inverse)) if half_flat.any() else np.argsort(inverse, kind="stable")
        start = np.searchsorted(inverse[order], np.arange(len(uniq)))
    e = len(uniq)
    edge_vertices = np.stack([uniq // width, uniq % width], axis=1).astype(np.int64)
    count = np.bincount(inverse[~half_flat], minlength=e) if half_flat.any() else np.bincount(inverse, minlength=e)
    edge_half = np.full((e, 2), -1, np.int64)
    edge_half[:, 0] = np.where(count >= 1, order[start], -1)
    two = np.flatnonzero(count >= 2)
    edge_half[two, 1] = order[start[two] + 1]
    # degenerate sides (both ends one welded vertex) are not edges of the surface
    degenerate = edge_vertices[:, 0] == edge_vertices[:, 1]
    edge_half[degenerate] = -1
    edge_faces = np.where(edge_half >= 0, edge_half // 3, -1)
    fn, face_d, dihedral, _ = _face_geometry(wpos, corners, edge_faces, cross, length)
    mids = np.asarray(mesh.material_ids, dtype=np.int32).reshape(-1)
    if len(mids) != f:
        mids = np.zeros(f, np.int32)
    border = (edge_faces[:, 1] >= 0) & (mids[edge_faces[:, 0].clip(0)] != mids[edge_faces[:, 1].clip(0)])
    return _Base(wpos, welded, corners, fn, face_d, edge_vertices, edge_faces, edge_half, inverse.reshape(f, 3),
                 dihedral, border & ~degenerate, mids, rep, length)


def _face_geometry(wpos: np.ndarray, corners: np.ndarray, edge_faces: np.ndarray | None, cross=None, length=None):
    """Unit face normals (0 where a face has no area), their planes' offsets, the
    edges' dihedral angles (NaN on boundaries; None without ``edge_faces``) and twice the
    faces' areas, of welded positions ``wpos`` (``cross``, ``length``: the faces' cross
    products and their lengths, when made already)."""
    if cross is None:
        cross = triangle_cross(wpos, corners) if len(corners) else np.zeros((0, 3))
        length = np.sqrt(np.einsum("ij,ij->i", cross, cross))
    with np.errstate(invalid="ignore", divide="ignore"):
        fn = np.where(length[:, None] > 0, cross / length[:, None], 0.0)
    face_d = np.einsum("ij,ij->i", fn, wpos[corners[:, 0]]) if len(corners) else np.zeros(0)
    if edge_faces is None:
        return fn, face_d, None, length
    f0, f1 = edge_faces[:, 0].clip(0), edge_faces[:, 1].clip(0)
    cos = sum(fn[:, k][f0] * fn[:, k][f1] for k in range(3))
    dihedral = np.where(edge_faces[:, 1] >= 0, np.arccos(np.clip(cos, -1.0, 1.0)), np.nan)
    return fn, face_d, dihedral, length


def _posed(rest: _Base, mesh) -> _Base:
    """The :class:`_Base` of ``mesh``, a pose of the mesh ``rest`` was made of (the same
    vertices, moved): the welding and the edge table are the rest pose's, the faces'
    normals the pose's own; the dihedral angles stay the rest's, which its creases were
    judged by (a pose keeps its rest's creases: :func:`_posed_angle`)."""
    wpos = np.asarray(mesh.positions, dtype=np.float64).take(rest.rep, axis=0)
    fn, face_d, _, length = _face_geometry(wpos, rest.corners, None)
    return _Base(wpos, rest.welded, rest.corners, fn, face_d, rest.edge_vertices, rest.edge_faces, rest.edge_half,
                 rest.face_edges, rest.dihedral, rest.border, rest.material_ids, rest.rep, length)


def _with_angle(base: _Base, mesh, crease_angle: float) -> Topology:
    f = len(base.corners)
    e = len(base.edge_vertices)
    # smoothing fans: the mesh module's auto-smooth fans, one per corner; fans
    # at one vertex with the very same normal count as one
    if f:
        vw = len(base.positions)
        group, group_normal = fan_normals(base.positions, base.corners, math.radians(min(crease_angle, 180.0)),
                                          welded=(np.arange(vw), vw))
        present = np.zeros(len(group_normal), dtype=bool)
        present[group] = True
        if not present.all():                                         # (unused vertices at 180 degrees)
            renumber = np.cumsum(present) - 1
            group, group_normal = renumber[group], group_normal[present]
        group_vertex = np.empty(len(group_normal), np.int64)
        group_vertex[group] = base.corners.reshape(-1)
        keys = np.concatenate([group_vertex[:, None], float_bits(group_normal)], axis=1)
        merged, nf = row_ids(keys)
        fan = merged[group]
        rep = np.zeros(nf, np.int64)
        rep[fan] = np.arange(len(fan))
        fan_normals_ = group_normal[group[rep]].astype(np.float64)
        fan_vertex = base.corners.reshape(-1)[rep]
        fan_d = np.einsum("ij,ij->i", fan_normals_, base.positions[fan_vertex])
        fan_of_corner = fan.reshape(f, 3)
    else:
        fan_normals_, fan_d = np.zeros((0, 3)), np.zeros(0)
        fan_of_corner = np.zeros((0, 3), np.int64)
        fan = np.zeros(0, np.int64)
    # an edge is smooth when both its faces use the same fans at both its ends
    ef, eh = base.edge_faces, base.edge_half
    two = ef[:, 1] >= 0
    a = base.corners.reshape(-1)
    nxt = np.arange(3 * f, dtype=np.int64).reshape(-1, 3)[:, [1, 2, 0]].reshape(-1)

    def end_fans(h):
        """The fans at the low and the high end of half-edges ``h``."""
        at_start, at_end = fan[h], fan[nxt[h]]
        low_first = a[h] < a[nxt[h]]
        return np.where(low_first, at_start, at_end), np.where(low_first, at_end, at_start)

    smooth = np.zeros(e, bool)
    if two.any():
        lo0, hi0 = end_fans(eh[two, 0])
        lo1, hi1 = end_fans(eh[two, 1])
        smooth[two] = (lo0 == lo1) & (hi0 == hi1)
    sharp_edges = np.flatnonzero(two & ~smooth)
    # per sharp edge and side (its two faces): the fans at its two ends and the half-edge on it
    sharp_half = eh[sharp_edges]                                      # (S, 2)
    sharp_fans = np.zeros((len(sharp_edges), 2, 2), np.int64)
    for side in (0, 1):
        sharp_fans[:, side, 0], sharp_fans[:, side, 1] = end_fans(sharp_half[:, side])

    kind = np.full(e, -1, np.int8)
    # (a degenerate face has no normal: no crease beside it)
    solid = (base.face_normals != 0).any(axis=1)
    crease = two & (base.dihedral > math.radians(crease_angle)) & solid[ef[:, 0].clip(0)] & solid[ef[:, 1].clip(0)]
    kind[crease] = CREASE
    kind[base.border] = BORDER
    boundary = (ef[:, 0] >= 0) & ~two
    crack, partner = _cracks(base.positions, base.edge_vertices, np.flatnonzero(boundary))
    if len(crack):
        # a seam that folds (the faces on its sides meet sharper than the crease angle) stays a line
        cos = np.einsum("ij,ij->i", base.face_normals[ef[crack, 0]], base.face_normals[ef[partner, 0]])
        smooth_seam = cos >= math.cos(math.radians(crease_angle))
        crack, partner = crack[smooth_seam], partner[smooth_seam]
    boundary[crack] = False
    # one side of each crack stands for it on the outline: not the one whose partner is a crack of lower id
    is_crack = np.zeros(e, bool)
    is_crack[crack] = True
    crack_side = crack[~(is_crack[partner] & (partner < crack))]
    kind[boundary] = BOUNDARY
    static_edges = np.flatnonzero(kind >= 0)
    return Topology(crease_angle, base.positions, base.welded, base.corners, base.face_normals, base.face_d,
                    base.edge_vertices, ef, base.face_edges, base.dihedral, smooth, static_edges,
                    kind[static_edges], fan_of_corner, fan_normals_, fan_d, sharp_edges, sharp_fans, sharp_half,
                    base.material_ids, solid, crack_side,
                    0.5 * (base.positions.min(axis=0) + base.positions.max(axis=0)) if len(base.positions)
                    else np.zeros(3))


#: open edges closer than this share of the bounding box's diagonal to other open edges are a crack
CRACK_TOLERANCE = 2.0 ** -10
#: at most this many open edges are searched for cracks (the search is quadratic)
CRACK_SEARCH = 2000


def _cracks(positions: np.ndarray, edge_vertices: np.ndarray, open_edges: np.ndarray) -> tuple[np.ndarray,
                                                                                                  np.ndarray]:
    """The open edges that lie on other open edges (the two sides of a
    crack, a T-junction's long edge and its short ones, open edges lying on
    each other): those whose points at 1/4, 1/2 and 3/4 each lie within
    :data:`CRACK_TOLERANCE` of the diagonal from another open edge, and for
    each the open edge its middle lies on. Searched on meshes with at most
    :data:`CRACK_SEARCH` open edges."""
    n = len(open_edges)
    none = np.zeros(0, np.int64)
    if n < 2 or n > CRACK_SEARCH:
        return none, none
    lo, hi, diag = _extent(positions)
    tol = diag * CRACK_TOLERANCE
    a = positions[edge_vertices[open_edges, 0]]
    d = positions[edge_vertices[open_edges, 1]] - a
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    lo_e = np.minimum(a, a + d) - tol                               # each edge's box, grown by the tolerance
    hi_e = np.maximum(a, a + d) + tol
    axis = int(np.argmax(hi - lo))
    cand = np.arange(n)                                             # edges still possibly on others
    partner = np.full(n, -1, np.int64)
    for t in (0.5, 0.25, 0.75):
        pts = a[cand] + t * d[cand]
        order = np.argsort(pts[:, axis], kind="stable")             # chunks of nearby points ...
        hit = np.zeros(len(cand), bool)
        for s in range(0, len(cand), 128):
            rows = order[s:s + 128]
            q = pts[rows]
            near = np.flatnonzero(((lo_e <= q.max(axis=0)) & (hi_e >= q.min(axis=0))).all(axis=1))
            p = q[:, None, :] - a[near][None, :, :]                   # ... against the edges whose box meets theirs
            dn = d[near]
            u = np.clip(np.einsum("pej,ej->pe", p, dn) / dd[near], 0.0, 1.0)
            gap = p - u[..., None] * dn[None, :, :]
            dist2 = np.einsum("pej,pej->pe", gap, gap)
            dist2[cand[rows][:, None] == near[None, :]] = np.inf    # not its own edge
            hit[rows] = (dist2 <= tol * tol).any(axis=1)
            if t == 0.5 and len(near):
                partner[cand[rows]] = near[np.argmin(dist2, axis=1)]
        cand = cand[hit]
        if len(cand) == 0:
            break
    return open_edges[cand], open_edges[partner[cand]]


# -- the cache ------------------------------------------------------------------
_CACHE: dict[int, tuple[weakref.ref, tuple, _Base, dict[float, Topology]]] = {}


def _fingerprint(mesh) -> tuple:
    arrays = (mesh.positions, mesh.indices, mesh.material_ids)
    return tuple((id(a), None if a is None else a.shape) for a in arrays)


def topology(mesh, crease_angle: float) -> Topology:
    """The :class:`Topology` of ``mesh`` at ``crease_angle`` degrees, computed
    on first use and cached while the mesh lives (the welding and edge table
    are shared between crease angles)."""
    _sweep()
    key = id(mesh)
    fp = _fingerprint(mesh)
    entry = _CACHE.get(key)
    if entry is None or entry[0]() is not mesh or entry[1] != fp:
        entry = (weakref.ref(mesh), fp, _base_of(mesh), {})
        _CACHE[key] = entry
    angles = entry[3]
    angle = float(crease_angle)
    topo = angles.get(angle)
    if topo is None:
        if len(angles) >= 8:
            angles.clear()
        rest = mesh.rest if _is_pose(mesh) else None
        topo = angles[angle] = _with_angle(entry[2], mesh, angle) if rest is None else \
            _posed_angle(topology(rest, angle), entry[2])
    return topo


def _is_pose(mesh) -> bool:
    """Whether ``mesh`` is a pose of ``mesh.rest`` (the same layout)."""
    rest = getattr(mesh, "rest", None)
    return rest is not None and rest.positions.shape == mesh.positions.shape and \
        rest.indices.shape == mesh.indices.shape


def _posed_angle(rest: Topology, base: _Base) -> Topology:
    """A pose's topology from its rest pose's: the same edges, creases (and the dihedral
    angles they were judged by), smoothing fans and cracks (a bend does not make a crease
    of a smooth edge); the faces' and the fans' normals and planes of the pose."""
    corners = base.corners
    nf = len(rest.fan_normals)
    flat = rest.fan_of_corner.reshape(-1)
    weighted = base.face_normals * base.double_area[:, None]           # area-weighted, as the rest's fans
    normals = np.stack([np.bincount(flat, weights=np.repeat(weighted[:, k], 3), minlength=nf) for k in range(3)],
                       axis=1)
    length = np.sqrt(np.einsum("ij,ij->i", normals, normals))
    normals = np.divide(normals, length[:, None], out=np.zeros_like(normals), where=length[:, None] > 0)
    fan_vertex = np.zeros(nf, np.int64)
    fan_vertex[flat] = corners.reshape(-1)
    fan_d = np.einsum("ij,ij->i", normals, base.positions[fan_vertex])
    pos = base.positions
    return Topology(rest.crease_angle, pos, base.welded, corners, base.face_normals, base.face_d,
                    base.edge_vertices, base.edge_faces, base.face_edges, base.dihedral, rest.edge_smooth,
                    rest.static_edges, rest.static_kind, rest.fan_of_corner, normals, fan_d, rest.sharp_edges,
                    rest.sharp_fans, rest.sharp_half, base.material_ids, (base.face_normals != 0).any(axis=1),
                    rest.cracks, 0.5 * np.add(*column_bounds(pos)) if len(pos) else np.zeros(3), rest)


def _base_of(mesh) -> _Base:
    """The welding and edges of ``mesh``: a pose of a rest mesh (``mesh.rest``, the same
    layout) reuses the rest's (cached with it), the others are made."""
    if not _is_pose(mesh):
        return _base(mesh)
    rest = mesh.rest
    key, fp = id(rest), _fingerprint(rest)
    entry = _CACHE.get(key)
    if entry is None or entry[0]() is not rest or entry[1] != fp:
        entry = _CACHE[key] = (weakref.ref(rest), fp, _base(rest), {})
    return _posed(entry[2], mesh)


def forget(mesh) -> None:
    """Drop the cached topology of ``mesh`` (after editing its arrays in place)."""
    _CACHE.pop(id(mesh), None)


def _sweep() -> None:
    dead = [k for k, v in _CACHE.items() if v[0]() is None]
    for k in dead:
        del _CACHE[k]
