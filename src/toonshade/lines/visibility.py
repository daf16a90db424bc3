"""Which parts of the feature segments are seen: a test against the depth of
the geometry pass, then a split where visibility changes.

The depth image is what GL's depth buffer holds (window depth 0..1, 1 where
nothing was drawn), rows bottom first, as ``Framebuffer.read(attachment=-1,
dtype="f4")`` returns it, at the target's resolution (``scale`` target
pixels per output pixel when supersampling), possibly only a window of it
(``origin``: the target pixel of its first element; outside it counts as
empty). :func:`toonshade.lines.depth.render_depth` draws one.

Each segment is sampled at least every ``step`` output pixels. Two tests,
by what the sample lies on:

* **On the mesh's edges** (creases, boundaries, borders, the polygonal
  contour: everything but the smooth contour) the test is exact against the
  polygons the depth buffer holds: an edge is seen where one of its faces
  that faces the camera is. For each tap within ``reach`` output pixels the
  face's own window depth there is known (it is affine on the screen), so a
  tap inside the face (on screen) that holds at least that depth, less
  :data:`PLANE_TOLERANCE` footprints, shows the face; an occluder one
  footprint in front of the edge hides it however steep the face. Where no
  tap lies inside the faces (thinner than a pixel), a tap must reach both
  the edge's depth and the nearer face's plane, or show the background. A
  static edge is also seen where a tap lies ``jump`` footprints beyond it;
  a contour needs that too (what it hides lies deeper: an occluding contour,
  not a fold in the noise of a scan).
* **The smooth contour** lies inside the polygons, on faces folded behind
  the front ones, so no depth buffer tells whether it is seen: a sample is
  visible when some depth within ``reach`` of it lies at or beyond its own
  depth less a bias (the nearest-depth rule of lines.md), and only within
  ``agree`` pixels of a polygonal-contour sample that is seen. The bias is
  ``reach`` footprints times the tangent of the angle at which the surface
  is seen, the tangent capped at ``max_tan`` (a constant part, a footprint
  more, changed no stroke on any model once the faces' own depth decided the
  static edges); a contour also needs what it hides ``jump`` footprints deeper.

All of that but the depth itself is known before the depth pass ends
(:func:`sample`, run by :func:`toonshade.lines.prepare`): the samples'
pixels, the window depth each must see, and the faces' depth and
barycentric maps, so that the test after the depth is gathers, maxima and
compares.
Which contour is drawn, so that it agrees with the rasterised polygons: the
smooth contour (interpolated from the vertex normals) lies inside the
polygons, a little or, on a coarse mesh, far; the polygonal contour (edges
between faces towards and away from the camera) is what the depth buffer's
silhouette is made of. The rule (:func:`_disagree`):

* the outline against the background is the polygonal contour's (over
  every edge): its samples whose neighbourhood reaches the background are
  drawn, and other lines within :data:`OVERLAP` of them are not (drawn once);
* a smooth-contour sample is drawn where it lies within ``agree`` pixels
  (:data:`AGREE`) of the polygonal contour (seen or not), and not within
  ``agree`` of that outline;
* the polygonal contour inside the outline is drawn where it is seen, on
  edges at least 2 ``agree`` long on screen (a coarse mesh), and no drawn
  smooth-contour sample lies within ``agree`` + ``step`` of it.

So the outline is whole and exact, dense models keep their smooth inner
contours, and coarse ones get their polygons'.
Runs of one visibility shorter than ``min_run`` pixels inside a segment are
given to their neighbours (a stub of a hidden edge poking out at a corner,
a speck of a visible one behind a silhouette), then segments are cut where
visibility changes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .features import EDGE_ON, EXACT, FACE, SMOOTH, Segments
from .near import PixelSet
from .topology import CONTOUR

#: pixels: how close the smooth contour must lie to the polygonal one to be drawn (:func:`_disagree`)
AGREE = 2.0
#: pixels: a line this close to the drawn outline is the outline (drawn once, by the polygons)
OVERLAP = 1.0
#: pixel footprints: an edge is seen where one of its faces' planes is, within this much in depth
#: (the depth buffer's rounding; an occluder a footprint in front hides it)
PLANE_TOLERANCE = 0.25
#: window depth: the least tolerance, a few steps of a 24-bit depth buffer
DEPTH_ULPS = 4.0 / (1 << 24)

#: node ids from here on are cut points (ends that meet nothing)
CUT_NODE = np.int64(1) << np.int64(60)


@dataclass(eq=False)
class Pieces:
    """Feature segments cut where their visibility changes."""

    p0: np.ndarray          # (P, 3) model space
    p1: np.ndarray
    q0: np.ndarray          # (P, 2) output pixels, x right, y down, (0, 0) the image's top-left corner
    q1: np.ndarray
    node0: np.ndarray       # (P,) int64 (cut ends get unique ids >= CUT_NODE)
    node1: np.ndarray
    kind: np.ndarray        # (P,) int8
    element: np.ndarray     # (P,) int64
    visible: np.ndarray     # (P,) bool

    def __len__(self) -> int:
        return len(self.kind)

    def take(self, index) -> "Pieces":
        return Pieces(*(getattr(self, n)[index] for n in
                        ("p0", "p1", "q0", "q1", "node0", "node1", "kind", "element", "visible")))


@dataclass
class Projector:
    """Model space -> output pixels (y down) and eye depth, for one frame."""

    mvp: np.ndarray                 # (4, 4) projection @ view @ model
    projection: np.ndarray          # (4, 4)
    size: tuple[int, int]           # output pixels (width, height)

    @property
    def perspective(self) -> bool:
        return abs(float(self.projection[3, 3])) < 0.5

    def clip(self, p: np.ndarray) -> np.ndarray:
        m = self.mvp
        return p @ m[:, :3].T + m[:, 3]

    def pixels(self, clip: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(output pixels (n, 2) y down, eye depth (n,)) of clip coordinates."""
        w = clip[:, 3]
        inv = 1.0 / np.where(np.abs(w) > 1e-30, w, 1e-30)
        q = np.empty((len(clip), 2))
        np.multiply(clip[:, 0] * inv + 1.0, 0.5 * self.size[0], out=q[:, 0])
        np.multiply(1.0 - clip[:, 1] * inv, 0.5 * self.size[1], out=q[:, 1])
        return q, self.eye_depth_of_clip(clip)

    def eye_depth_of_clip(self, clip: np.ndarray) -> np.ndarray:
        if self.perspective:
            return clip[:, 3]
        a, b = float(self.projection[2, 2]), float(self.projection[2, 3])
        return (b - clip[:, 2]) / a if a else np.zeros(len(clip))

    def eye_depth_of_window(self, z: np.ndarray) -> np.ndarray:
        """Eye depth (distance along the view axis) of window depths 0..1."""
        a, b = float(self.projection[2, 2]), float(self.projection[2, 3])
        ndc = 2.0 * z - 1.0
        if self.perspective:
            with np.errstate(divide="ignore"):
                return b / (ndc + a)
        return (ndc - b) / -a

    def footprint(self, depth: np.ndarray) -> np.ndarray:
        """Eye-space length of one output pixel at eye depth ``depth``."""
        k = 2.0 / (abs(float(self.projection[1, 1])) * self.size[1])
        return depth * k if self.perspective else np.full_like(depth, k)


@dataclass(eq=False)
class Samples:
    """Segments sampled on the screen, with the window depth each sample's
    neighbourhood must reach for it to be seen: all that the test needs
    before the depth is known (:func:`sample`)."""

    segs: Segments          # those in front of the camera
    clip: np.ndarray        # (2S, 4) clip coordinates of their p0s, then their p1s
    q0: np.ndarray          # (S, 2) output pixels
    q1: np.ndarray
    length: np.ndarray      # (S,) output pixels
    reach: float            # neighbourhood radius, output pixels
    n: np.ndarray | None = None       # (S,) samples per segment (None: not sampled)
    start: np.ndarray | None = None   # (S,) first sample of each segment
    sid: np.ndarray | None = None     # (T,) segment of each sample
    k: np.ndarray | None = None       # (T,) index of each sample in its segment
    qx: np.ndarray | None = None      # (T,) output pixels, y down
    qy: np.ndarray | None = None
    threshold: np.ndarray | None = None   # (T,) window depth: seen where the neighbourhood's deepest reaches it
    new_segment: np.ndarray | None = None  # (T - 1,) sample i + 1 starts another segment than sample i
    inv_n: np.ndarray | None = None        # (S,) 1 / samples per segment
    taps_kept: tuple | None = None         # (window key, :func:`taps`) of the depth window last asked for
    role: np.ndarray | None = None         # (T,) Segments.role of each sample, where there are FACE ones
    faces: tuple | None = None             # (samples tested on their faces (A,), the window depth each face must
                                           #  show (A,), whether a contour (A,), the topology): see _on_faces


def sample(segs: Segments, proj: Projector, *, step: float = 1.5, reach: float = 1.0,
           max_tan: float = 4.0, jump: float = 3.0, max_samples: int = 512, depth_test: bool = True,
           topology=None) -> Samples:
    """Sample ``segs`` for :func:`classify` (see the module): the samples'
    pixels and the window depth each must see (the bias rule turned into the
    depth buffer's own terms, so the test after the depth pass is a compare).
    ``depth_test`` False: the segments projected only (nothing to test)."""
    s = len(segs)
    c = proj.clip(np.concatenate([segs.p0, segs.p1])) if s else np.zeros((0, 4))
    near = 1e-9
    if proj.perspective and s and not (c[:, 3] > near).all():     # behind the camera: not drawn
        keep = np.flatnonzero((c[:s, 3] > near) & (c[s:, 3] > near))
        segs = segs.take(keep)
        c = np.concatenate([c[:s].take(keep, axis=0), c[s:].take(keep, axis=0)])
        s = len(segs)
    if s == 0:
        z2 = np.zeros((0, 2))
        return Samples(segs, c, z2, z2, np.zeros(0), reach)
    qq, dd = proj.pixels(c)
    q0, q1, d0, d1 = qq[:s], qq[s:], dd[:s], dd[s:]
    dq = q1 - q0
    length = np.sqrt(dq[:, 0] * dq[:, 0] + dq[:, 1] * dq[:, 1])
    out = Samples(segs, c, q0, q1, length, reach)
    if not depth_test:
        return out
    n = np.minimum(np.ceil(length * (1.0 / step)), max_samples).astype(np.int64)
    np.maximum(n, 1, out=n)
    total = int(n.sum())
    start = np.cumsum(n) - n
    sid = np.repeat(np.arange(s), n)
    k = np.arange(total) - start.take(sid)
    u = (k + 0.5) * (1.0 / n).take(sid)                            # screen fraction of each sample
    qx = q0[:, 0].take(sid) + u * dq[:, 0].take(sid)
    qy = q0[:, 1].take(sid) + u * dq[:, 1].take(sid)
    # seen: the deepest depth near the sample lies beyond its own depth less
    # the bias; a contour sample also needs what it hides `jump` footprints
    # deeper. That limit is the sample's depth plus `coef` footprints (per
    # segment), turned into a window depth (monotonic in eye depth), capped
    # at 1 (the empty background is seen past everything); behind: never
    # seen (2).
    coef = -(reach * np.minimum(segs.tan, max_tan))
    if jump > 0:
        coef = np.where(segs.tan < EDGE_ON, coef, np.maximum(coef, jump))
    per_depth = float(proj.footprint(np.ones(1))[0])               # footprint per unit of eye depth (or fixed)
    a, b = float(proj.projection[2, 2]), float(proj.projection[2, 3])
    if proj.perspective:
        # limit = d (1 + k coef); 1 / d is linear on the screen; window depth
        # 0.5 (b / limit - a) + 0.5; a limit at or behind the eye: always seen
        inv_d = (lambda i0, i1: i0.take(sid) + u * (i1 - i0).take(sid))(1.0 / d0, 1.0 / d1)

        def window(coef):
            grow = 1.0 + per_depth * coef
            ahead = grow > 0
            scale = np.where(ahead, 0.5 * b / np.where(ahead, grow, 1.0), -np.inf)
            return inv_d * (scale if np.ndim(scale) == 0 else scale.take(sid)) + (0.5 - 0.5 * a)
    else:
        depth_at = d0.take(sid) + u * (d1 - d0).take(sid)

        def window(coef):
            return 0.5 * (b - a * (depth_at + (per_depth * coef if np.ndim(coef) == 0 else
                                                (per_depth * coef).take(sid)))) + 0.5
    threshold = window(coef)
    planar = ((segs.faces[:, 0] >= 0) | (segs.faces[:, 1] >= 0)) if topology is not None else None
    if planar is not None and planar.any():
        # an edge is seen where one of its faces is: a tap inside the face
        # (on screen) whose depth reaches the face's own there, less the
        # tolerance (:func:`_on_faces`: the faces' maps are made there, for
        # the few samples that need them); a static edge also where a tap lies
        # `jump` footprints beyond it, a contour only there too (what it
        # hides lies deeper: it is an occluding contour, not a fold in noise)
        at = np.flatnonzero(planar.take(sid))
        z0 = window(0.0).take(at)
        zf = np.maximum(z0 - window(-1.0).take(at), 0.0)           # window depth of one footprint
        threshold[at] = window(max(jump, 0.0)).take(at)
        seg_at = sid.take(at)
        on_face = np.where(segs.behind.take(seg_at), 2.0, z0 - np.maximum(PLANE_TOLERANCE * zf, DEPTH_ULPS))
        out.faces = (at, np.minimum(on_face, 1.0), segs.kind.take(seg_at) == CONTOUR, topology)
    np.minimum(threshold, 1.0, out=threshold)
    threshold[segs.behind.take(sid)] = 2.0
    out.n, out.start, out.sid, out.k, out.qx, out.qy, out.threshold = n, start, sid, k, qx, qy, threshold
    out.new_segment = sid[1:] != sid[:-1]
    out.inv_n = 1.0 / n
    if (segs.role >= FACE).any():
        out.role = segs.role.take(sid)
    return out


def _face_maps(segs: Segments, proj: Projector, topology) -> np.ndarray:
    """(S, 2, 3, 3): for each of a segment's two faces (``topology``'s), the
    window depth and two barycentric coordinates as affine maps of the
    output pixel (x right, y down): rows (depth, l1, l2), columns (d/dx,
    d/dy, value at (0, 0)). A missing face, one that has no area on the
    screen, or one with a corner behind the camera is inside nowhere (l1 = -1)."""
    faces = segs.faces
    pts = topology.positions.take(topology.corners.take(faces.clip(0), axis=0), axis=0)   # (S, 2, 3, 3)
    c = proj.clip(pts.reshape(-1, 3))
    q, _ = proj.pixels(c)
    w = c[:, 3]
    ok = (w > 1e-9) if proj.perspective else np.ones(len(w), bool)
    z = 0.5 * c[:, 2] / np.where(ok, w, 1.0) + 0.5
    shape = faces.shape + (3,)
    x, y, z, ok = q[:, 0].reshape(shape), q[:, 1].reshape(shape), z.reshape(shape), ok.reshape(shape)
    e1x, e1y, e2x, e2y = x[..., 1] - x[..., 0], y[..., 1] - y[..., 0], x[..., 2] - x[..., 0], y[..., 2] - y[..., 0]
    det = e1x * e2y - e1y * e2x
    valid = ok.all(axis=2) & (np.abs(det) > 1e-9) & (faces >= 0)
    inv = np.where(valid, 1.0 / np.where(valid, det, 1.0), 0.0)
    m = np.zeros(faces.shape + (3, 3))
    m[..., 1, 0], m[..., 1, 1] = e2y * inv, -e2x * inv
    m[..., 2, 0], m[..., 2, 1] = -e1y * inv, e1x * inv
    for k in (1, 2):
        m[..., k, 2] = -(x[..., 0] * m[..., k, 0] + y[..., 0] * m[..., k, 1])
    dz1, dz2 = z[..., 1] - z[..., 0], z[..., 2] - z[..., 0]
    m[..., 0, :2] = dz1[..., None] * m[..., 1, :2] + dz2[..., None] * m[..., 2, :2]
    m[~valid, 1, 2] = -1.0
    return m


def _seen_by_polygons(smp: Samples, pts: np.ndarray, vis: np.ndarray, radius: float,
                      size: tuple[int, int]) -> None:
    """The smooth contour lies on polygons folded behind the front ones, so
    the depth buffer cannot tell whether it is seen: a smooth-contour sample
    is seen (besides its own test) only within ``radius`` of a polygonal
    contour sample that is (tested exactly, on its faces). ``pts``: the
    samples' pixels. In place."""
    role = smp.role
    smooth = np.flatnonzero(role == SMOOTH)
    if len(smooth) == 0:
        return
    face = np.flatnonzero(role >= FACE)
    face = face.compress(vis.take(face))
    vis[smooth] &= PixelSet(pts.take(face, axis=0), size, radius).near(pts.take(smooth, axis=0), radius)


def _disagree(smp: Samples, pts: np.ndarray, vis: np.ndarray, open_: np.ndarray, radius: float, cover: float,
              size: tuple[int, int]) -> np.ndarray:
    """The samples not drawn, by the rule that makes the contour agree with
    the rasterised polygons (see the module). ``open_``: the sample's
    neighbourhood reaches the background; ``pts``: the samples' pixels."""
    role = smp.role
    smooth, face = np.flatnonzero(role == SMOOTH), np.flatnonzero(role >= FACE)
    exact = np.flatnonzero(role == EXACT)
    drop = np.ones(len(role), bool)
    outline = vis.take(face) & open_.take(face)                    # the polygons' silhouette: always drawn
    drop[face.compress(outline)] = False
    drawn_outline = PixelSet(pts.take(face.compress(outline), axis=0), size, max(OVERLAP, radius))
    if len(exact):                                                  # the outline drawn once: by the polygons
        drop[exact] = drawn_outline.near(pts.take(exact, axis=0), OVERLAP) & vis.take(exact)
    on_smooth_edge = role.take(face) == FACE
    if len(smooth) == 0:
        drop[face.compress(vis.take(face) & on_smooth_edge)] = False
        return drop
    ps, pf = pts.take(smooth, axis=0), pts.take(face, axis=0)
    agrees = PixelSet(pf, size, radius).near(ps, radius) & ~drawn_outline.near(ps, radius)
    drop[smooth.compress(agrees)] = False
    drawn = agrees & vis.take(smooth)
    # inside the outline, only on smooth edges, and only where the mesh is
    # coarse on screen: where its edges are short the smooth contour lies
    # within `radius` of the polygons anyway, and their contour's zig-zag is noise
    inner = vis.take(face) & ~outline & on_smooth_edge
    inner &= smp.length.take(smp.sid.take(face)) >= 2.0 * radius
    fill = ~PixelSet(ps.compress(drawn, axis=0), size, radius + cover).near(pf.compress(inner, axis=0),
                                                                            radius + cover)
    drop[face.compress(inner).compress(fill)] = False
    return drop


def _shown(vis: np.ndarray, drop: np.ndarray | None, visible_only: bool) -> np.ndarray | None:
    """Which of these pieces (or runs) are returned: not dropped, and seen
    where ``visible_only``; None for all of them."""
    if drop is None:
        return vis if visible_only else None
    return ~drop & vis if visible_only else ~drop


def _changes(vis: np.ndarray, drop: np.ndarray | None) -> np.ndarray:
    """(T - 1,) where visibility, or whether a sample is drawn, changes."""
    change = vis[1:] != vis[:-1]
    if drop is not None:
        change |= drop[1:] != drop[:-1]
    return change


def classify(segs: Segments, proj: Projector, depth: np.ndarray | None, *, scale: float = 1.0,
             origin: tuple[int, int] = (0, 0), step: float = 1.5, reach: float = 1.0,
             max_tan: float = 4.0, min_run: float = 2.5, jump: float = 3.0, max_samples: int = 512,
             samples: Samples | None = None, visible_only: bool = False, agree: float = AGREE,
             topology=None) -> Pieces:
    """Cut ``segs`` into visible and hidden pieces (see the module). With
    ``depth`` None every piece not ``behind`` counts as visible. ``samples``:
    :func:`sample` of ``segs`` with these parameters, made beforehand (while
    the depth is still being drawn); made here when None. ``visible_only``:
    return the visible pieces alone (the hidden ones are not cut out).

    Samples are spaced evenly on the screen: the projected segment is a
    straight line, and 1 / eye depth is linear along it (perspective), so a
    sample needs no projection of its own; a cut's screen fraction is turned
    back into the segment's own fraction only where visibility changes."""
    if samples is None or (depth is not None and samples.sid is None):
        samples = sample(segs, proj, step=step, reach=reach, max_tan=max_tan, jump=jump,
                         max_samples=max_samples, depth_test=depth is not None, topology=topology)
    segs, c, q0, q1 = samples.segs, samples.clip, samples.q0, samples.q1
    s = len(segs)
    if s == 0:
        z2, zi = np.zeros((0, 2)), np.zeros(0, np.int64)
        return Pieces(segs.p0, segs.p1, z2, z2, zi, zi, segs.kind, segs.element, np.zeros(0, bool))
    if depth is None:                                             # no depth: the smooth contour stands alone
        drop = segs.role >= FACE
        return _whole(segs, q0, q1, ~segs.behind, _shown(~segs.behind, drop if drop.any() else None, visible_only))
    sid, start, k = samples.sid, samples.start, samples.k
    total = len(sid)
    inv_n = samples.inv_n
    new_segment = samples.new_segment
    vis, open_ = _test(samples, depth, proj, scale, origin)
    drop = None
    if samples.role is not None:
        pts = np.stack([samples.qx, samples.qy], axis=1)
        _seen_by_polygons(samples, pts, vis, agree, proj.size)
        drop = _disagree(samples, pts, vis, open_, agree, step, proj.size)
    # fast path: segments of one visibility throughout
    change = _changes(vis, drop)
    inner = change & ~new_segment
    if not inner.any():
        seen = vis.take(start)
        return _whole(segs, q0, q1, seen, _shown(seen, None if drop is None else drop.take(start), visible_only))
    # short runs cleaned in the segments that change visibility (the rest have one run each)
    mixed = np.zeros(s, bool)
    mixed[sid[1:][inner]] = True
    at = np.flatnonzero(mixed.take(sid))
    sample_len = samples.length * inv_n
    for flags in (vis, drop):
        if flags is None:
            continue
        cleaned = _clean_runs(flags.take(at), sid.take(at), sample_len, min_run)
        if cleaned is not None:
            flags[at] = cleaned
    # runs: cut points where visibility (or what is drawn) changes within a segment
    brk = np.ones(total, bool)
    np.logical_or(new_segment, _changes(vis, drop), out=brk[1:])
    rstart = np.flatnonzero(brk)
    rend = np.append(rstart[1:], total)
    shown = _shown(vis.take(rstart), None if drop is None else drop.take(rstart), visible_only)
    if shown is not None:
        rstart, rend = rstart[shown], rend[shown]
    rs = sid.take(rstart)
    ua = k.take(rstart) * inv_n.take(rs)
    ub = (k.take(rend - 1) + 1) * inv_n.take(rs)
    p0, p1, qa, qb = (x.take(rs, axis=0) for x in (segs.p0, segs.p1, q0, q1))
    cut = np.flatnonzero((ua > 0) | (ub < 1))                      # runs that end inside their segment
    if len(cut):
        rc, uac, ubc = rs.take(cut), ua.take(cut), ub.take(cut)
        w0, w1 = c[:, 3].take(rc), c[:, 3].take(s + rc)
        ta, tb = _segment_fraction(uac, w0, w1, proj.perspective), _segment_fraction(ubc, w0, w1, proj.perspective)
        a0, b0 = p0.take(cut, axis=0), qa.take(cut, axis=0)
        dp, dq = p1.take(cut, axis=0) - a0, qb.take(cut, axis=0) - b0
        _put_rows(p0, cut, a0 + ta[:, None] * dp)
        _put_rows(p1, cut, a0 + tb[:, None] * dp)
        _put_rows(qa, cut, b0 + uac[:, None] * dq)
        _put_rows(qb, cut, b0 + ubc[:, None] * dq)
    r = np.arange(len(rs), dtype=np.int64)
    node0 = np.where(ua == 0, segs.node0.take(rs), CUT_NODE + 2 * r)
    node1 = np.where(ub == 1, segs.node1.take(rs), CUT_NODE + 2 * r + 1)
    return Pieces(p0, p1, qa, qb, node0, node1, segs.kind.take(rs), segs.element.take(rs), vis.take(rstart))


def _put_rows(a: np.ndarray, rows: np.ndarray, values: np.ndarray) -> None:
    """``a[rows] = values`` for a C-contiguous (n, k) ``a``, through its flat
    view (numpy's row scatter is slow for short rows; a flat put is not)."""
    k = a.shape[1]
    np.put(a, (rows[:, None] * k + np.arange(k)).reshape(-1), values)


def _segment_fraction(u: np.ndarray, w0: np.ndarray, w1: np.ndarray, perspective: bool) -> np.ndarray:
    """The fraction along the segment (model space) of screen fraction ``u``
    between ends of clip w ``w0``, ``w1``."""
    if not perspective:
        return u
    t = u * w0 / ((1.0 - u) * w1 + u * w0)
    return np.where((u == 0) | (u == 1), u, t)


def _whole(segs: Segments, q0, q1, vis, shown: np.ndarray | None = None) -> Pieces:
    """The segments as pieces, whole; ``shown``: only those (a mask)."""
    if shown is not None:
        i = np.flatnonzero(shown)
        return Pieces(*(x.take(i, axis=0) for x in (segs.p0, segs.p1, q0, q1, segs.node0, segs.node1, segs.kind,
                                                      segs.element, vis)))
    return Pieces(segs.p0, segs.p1, q0, q1, segs.node0, segs.node1, segs.kind, segs.element, vis)


def taps(smp: Samples, proj: Projector, scale: float, origin: tuple[int, int], shape: tuple[int, int],
         unorm: bool = False) -> tuple:
    """Where :func:`classify`'s test reads a depth window of ``shape`` (h, w)
    whose first pixel is target pixel ``origin``, at ``scale`` target pixels
    per output pixel: each sample's flat index (its neighbourhood's corner),
    whether the neighbourhood lies inside, the radius, and the thresholds in
    the window's units (``unorm``: uint32 as the buffer holds it). Nothing
    here needs the depth itself, so :meth:`toonshade.lines.LineFrame.expect`
    works it out while the depth is still being drawn; kept on ``smp``."""
    key = (float(scale), tuple(int(v) for v in origin), tuple(int(v) for v in shape), bool(unorm))
    kept = smp.taps_kept
    if kept is not None and kept[0] == key:
        return kept[1]
    reach = smp.reach
    r = max(1, int(round(reach * scale))) if reach > 0 else 0
    hgt, wid = key[2]
    threshold = smp.threshold * 4294967295.0 if unorm else smp.threshold
    if wid <= 2 * r or hgt <= 2 * r:
        out = (None, None, r, threshold, None)
    else:
        ix = np.floor(smp.qx * scale - origin[0]).astype(np.int64)
        iy = np.floor((proj.size[1] - smp.qy) * scale - origin[1]).astype(np.int64)     # GL rows, bottom first
        inside = (ix >= r) & (ix < wid - r) & (iy >= r) & (iy < hgt - r)
        ix, iy = ix.clip(r, wid - 1 - r), iy.clip(r, hgt - 1 - r)
        corner = iy * wid + ix - (r * wid + r)
        planes = None
        if smp.faces is not None:
            # the corner tap's offset from each sample (output pixels, y down)
            at, on_face, contour, topology = smp.faces
            bx = (ix.take(at) + (0.5 - r) + origin[0]) / scale - smp.qx.take(at)
            by = proj.size[1] - (iy.take(at) + (0.5 - r) + origin[1]) / scale - smp.qy.take(at)
            planes = (at, bx, by, on_face * 4294967295.0 if unorm else on_face, contour, topology)
        out = (corner, inside, r, threshold, planes)
    smp.taps_kept = (key, out)
    return out


def _test(smp: Samples, depth, proj: Projector, scale, origin) -> tuple[np.ndarray, np.ndarray]:
    """Visible flags of the samples: the deepest depth within the reach of
    each reaches its threshold (:func:`sample`); and whether that deepest
    depth is the empty background (the sample lies on the outline). A
    sample whose neighbourhood leaves the depth window sees nothing there
    (the empty background: seen unless behind)."""
    hgt, wid = depth.shape
    unorm = depth.dtype == np.uint32                              # read as the buffer holds it
    corner, inside, r, threshold, planes = taps(smp, proj, scale, origin, depth.shape, unorm)
    empty = np.iinfo(np.uint32).max if unorm else 1.0                # the cleared buffer: nothing drawn
    if corner is None:
        return threshold <= empty, np.ones(len(threshold), bool)
    flat = np.ascontiguousarray(depth, None if unorm else np.float32).reshape(-1)
    raw = flat.take(corner)
    tap = np.empty_like(raw)
    for dy in range(2 * r + 1):                                   # flat offsets from the corner: a view
        for dx in range(2 * r + 1):                               #  of the window shifted, no bounds to check
            if dy or dx:
                np.take(flat[dy * wid + dx:], corner, out=tap)
                np.maximum(raw, tap, out=raw)
    raw[~inside] = empty
    vis = raw >= threshold
    if planes is not None:
        _on_faces(smp, proj, scale, unorm, flat, wid, corner, r, planes, inside, vis, raw, empty)
    return vis, raw >= empty


def _on_faces(smp: Samples, proj: Projector, scale: float, unorm: bool, flat, wid, corner, r, planes, inside,
              vis, raw, empty) -> None:
    """The edge samples' test on their faces: seen where a tap inside one of
    their faces (on screen) reaches that face's depth there, less the
    tolerance; where no tap lies inside them (faces thinner than a pixel),
    where a tap reaches both the edge's depth and the nearer of their planes
    there, or shows the background. A static edge seen past (``vis``) needs
    no more; a contour needs both, and one whose neighbourhood reaches the
    background (``raw``: the deepest tap) is the outline, seen. In place."""
    at, bx, by, on_face, contour, topology = planes
    past = vis.take(at)
    sel = np.flatnonzero(np.where(contour, past & (raw.take(at) < empty), ~past) & inside.take(at))
    if len(sel) == 0:
        return
    at = at.take(sel)
    # the faces' maps, for the segments of these samples only: each face's
    # depth rise and barycentrics at tap (dx, dy) = base + dx step_x + dy step_y
    segs, inverse = np.unique(smp.sid.take(at), return_inverse=True)
    m = _face_maps(smp.segs.take(segs), proj, topology)
    ms = m.take(inverse.reshape(-1), axis=0)                        # (C, 2, 3, 3)
    gx, gy = ms[..., 0], ms[..., 1]
    qx, qy = smp.qx.take(at)[:, None, None], smp.qy.take(at)[:, None, None]
    base = gx * (qx + bx.take(sel)[:, None, None]) + gy * (qy + by.take(sel)[:, None, None]) + ms[..., 2]
    base[:, :, 0] = gx[:, :, 0] * bx.take(sel)[:, None] + gy[:, :, 0] * by.take(sel)[:, None]   # rise from the edge
    sx, sy = gx / scale, -gy / scale
    if unorm:
        for a in (base, sx, sy):
            a[:, :, 0] *= 4294967295.0
    corner_at = corner.take(at)
    n = 2 * r + 1
    taps = np.empty((n * n, len(at)))
    for k in range(n * n):
        taps[k] = flat.take(corner_at + ((k // n) * wid + k % n))
    background = taps >= empty
    best = np.full(len(at), -np.inf)                               # on the faces, inside them
    near = np.where(background.any(axis=0), np.inf, -np.inf)       # past the edge and their planes
    covered = np.zeros(len(at), bool)
    eps = 1e-6
    # the samples whose edge has two faces (an edge of one face holds it twice)
    two = np.flatnonzero((m[:, 0] != m[:, 1]).reshape(len(m), -1).any(axis=1).take(inverse.reshape(-1)))
    dx = np.tile(np.arange(n, dtype=np.float64), n)[:, None]       # each tap's offset from the corner
    dy = np.repeat(np.arange(n, dtype=np.float64), n)[:, None]
    for slot, rows in ((0, None), (1, two)):
        if rows is None:
            b, gx, gy = base[:, slot], sx[:, slot], sy[:, slot]              # (C, 3): rise, l1, l2
        elif len(rows) == 0:
            continue
        else:
            b, gx, gy = base[rows, slot], sx[rows, slot], sy[rows, slot]
        t = taps if rows is None else taps[:, rows]
        rise = b[:, 0] + dx * gx[:, 0] + dy * gy[:, 0]             # (taps, C)
        l1 = b[:, 1] + dx * gx[:, 1] + dy * gy[:, 1]
        l2 = b[:, 2] + dx * gx[:, 2] + dy * gy[:, 2]
        in_face = (l1 >= -eps) & (l2 >= -eps) & (l1 + l2 <= 1.0 + eps)
        val = t - rise
        face_best = np.where(in_face, val, -np.inf).max(axis=0)
        plane_best = (t - np.maximum(rise, 0.0)).max(axis=0)
        hit = in_face.any(axis=0)
        if rows is None:
            best, covered = face_best, hit
            np.maximum(near, plane_best, out=near)
        else:
            best[rows] = np.maximum(best[rows], face_best)
            covered[rows] |= hit
            near[rows] = np.maximum(near[rows], plane_best)
    seen = np.where(covered, best, near) >= on_face.take(sel)
    vis[at] = np.where(contour.take(sel), past.take(sel) & seen, seen)


def _clean_runs(vis: np.ndarray, sid: np.ndarray, sample_len: np.ndarray, min_run: float) -> np.ndarray | None:
    """Flip runs of one visibility shorter than ``min_run`` pixels that have
    a neighbour run in the same segment (so whole segments keep theirs);
    None where there is none to flip."""
    total = len(vis)
    brk = np.ones(total, bool)
    brk[1:] = (sid[1:] != sid[:-1]) | (vis[1:] != vis[:-1])
    run = np.cumsum(brk) - 1
    rstart = np.flatnonzero(brk)
    rsid = sid[rstart]
    rlen = np.bincount(run, weights=sample_len[sid], minlength=len(rstart))
    runs_per_seg = np.bincount(rsid)
    short = (rlen < min_run) & (runs_per_seg[rsid] > 1)
    if not short.any():
        return None
    # flip the shortest first; never both neighbours of a flipped run
    out = vis.copy()
    flip = short.copy()
    # a short run next to a short run of the same segment: keep the longer one
    same_prev = np.zeros(len(rstart), bool)
    same_prev[1:] = rsid[1:] == rsid[:-1]
    both = flip[1:] & flip[:-1] & same_prev[1:]
    if both.any():
        i = np.flatnonzero(both)
        longer_first = rlen[i] >= rlen[i + 1]
        flip[np.where(longer_first, i, i + 1)] = False
    out[flip[run]] = ~out[flip[run]]
    return out
