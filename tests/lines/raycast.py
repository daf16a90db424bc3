"""Exact visibility by ray casting, the reference the line engine's depth
test is checked against (tests/lines/test_hidden.py, bench/hidden.py): a
point is hidden when the segment from the eye to it crosses a triangle
before it, by more than ``margin`` (model units) along the ray."""
from __future__ import annotations

import numpy as np

from toonshade import lines
from toonshade.lines import visibility
from toonshade.lines.features import camera_in_model


def first_hits(triangles: np.ndarray, origin: np.ndarray, points: np.ndarray, chunk: int = 2_000_000) -> np.ndarray:
    """(N,) the fraction t in (0, 1] of the way from ``origin`` to each of
    ``points`` at which the first triangle (T, 3, 3) is crossed (1 + where none
    is), Moller-Trumbore in numpy, in chunks of rays x triangles."""
    points = np.asarray(points, np.float64)
    a = triangles[:, 0]
    e1, e2 = triangles[:, 1] - a, triangles[:, 2] - a
    out = np.full(len(points), 2.0)
    step = max(1, chunk // max(1, len(triangles)))
    for lo in range(0, len(points), step):
        d = points[lo:lo + step] - origin                          # (R, 3): t = 1 at the point
        p = np.cross(d[:, None, :], e2[None])                      # (R, T, 3)
        det = np.einsum("rtk,tk->rt", p, e1)
        ok = np.abs(det) > 1e-18
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = origin - a                                             # (T, 3)
        u = np.einsum("rtk,tk->rt", p, s) * inv
        q = np.cross(s, e1)                                        # (T, 3)
        v = np.einsum("rk,tk->rt", d, q) * inv
        t = (q * e2).sum(axis=1)[None] * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9)
        out[lo:lo + step] = np.where(hit, t, 2.0).min(axis=1)
    return out


def _along(proj, p0, p1, q0, q1, spacing: float):
    """Points every ``spacing`` output pixels along segments (model p0-p1,
    pixels q0-q1): (model points, pixels)."""
    length = np.sqrt(((q1 - q0) ** 2).sum(axis=1))
    n = np.maximum(1, np.ceil(length / spacing)).astype(np.int64)
    owner = np.repeat(np.arange(len(n)), n)
    k = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    u = ((k + 0.5) / n[owner])[:, None]
    if proj.perspective:                                           # screen fraction -> the segment's own
        w0, w1 = proj.clip(p0)[:, 3][owner][:, None], proj.clip(p1)[:, 3][owner][:, None]
        t = u * w0 / ((1.0 - u) * w1 + u * w0)
    else:
        t = u
    return p0[owner] + t * (p1[owner] - p0[owner]), q0[owner] + u * (q1[owner] - q0[owner])


def seen(mesh, frame, pts: np.ndarray, margin_px: float, tile: int = 16) -> np.ndarray:
    """(N,) whether each model point is seen: no triangle of ``mesh`` lies
    before it on the ray from the eye by more than ``margin_px`` footprints.
    Rays are cast in screen tiles of ``tile`` pixels against the triangles
    whose screen box meets the tile (triangles with a corner behind the
    camera meet every tile)."""
    topo = lines.topology(mesh, frame.params.crease_angle)
    pr = frame.projector
    eye = camera_in_model(frame.model_view)
    tri = topo.positions[topo.corners]
    c = pr.clip(topo.positions)
    qv = pr.pixels(c)[0][topo.corners]                            # (F, 3, 2)
    ahead = (c[:, 3] > 1e-9)[topo.corners].all(axis=1) if pr.perspective else np.ones(len(tri), bool)
    lo = np.where(ahead[:, None], np.floor(qv.min(axis=1) / tile), -1e9)
    hi = np.where(ahead[:, None], np.floor(qv.max(axis=1) / tile), 1e9)
    qp = pr.pixels(pr.clip(pts))[0]
    cell = np.floor(qp / tile).astype(np.int64)
    key = cell[:, 0] * 100003 + cell[:, 1]
    t = np.full(len(pts), 2.0)
    for k in np.unique(key):
        at = np.flatnonzero(key == k)
        cx, cy = cell[at[0]]
        cand = np.flatnonzero((lo[:, 0] <= cx) & (hi[:, 0] >= cx) & (lo[:, 1] <= cy) & (hi[:, 1] >= cy))
        if len(cand):
            t[at] = first_hits(tri[cand], eye, pts[at])
    dist = np.linalg.norm(pts - eye, axis=1)
    fp = pr.footprint(np.abs(pr.eye_depth_of_clip(pr.clip(pts))))
    return t >= 1.0 - margin_px * fp / np.maximum(dist, 1e-30)


def hidden_drawn(preview, mesh, model, view, proj, size, margin_px: float = 0.5, slack_px: float = 2.0,
                 **params) -> tuple[float, np.ndarray]:
    """Drawn length (output pixels) that shows no visible line: drawn points
    farther than ``slack_px`` on screen from every point of the mesh's own
    edges that can carry a line (polygonal contour, creases, boundaries,
    borders: the lines Freestyle and Line Art draw) that ray casting finds
    seen (no surface before it by more than ``margin_px`` pixel footprints).
    The smooth contour lies on polygons folded behind the front ones, so it
    is judged by the polygonal contour it stands for. Returns the length and
    the pixels of those drawn points."""
    from toonshade.lines.features import SMOOTH
    from toonshade.lines.near import PixelSet
    frame = lines.prepare(mesh, model, view, proj, size, **params)
    depth = preview.depth.render(mesh, frame.projector.mvp, size)
    p, pr = frame.params, frame.projector
    pieces = visibility.classify(frame.segments, pr, depth, step=p.step, reach=p.reach,
                                 jump=p.jump, samples=frame.samples, visible_only=True)
    if len(pieces) == 0:
        return 0.0, np.zeros((0, 2))
    _, q = _along(pr, pieces.p0, pieces.p1, pieces.q0, pieces.q1, 1.0)
    segs = frame.samples.segs
    segs = segs.take(np.flatnonzero((segs.role != SMOOTH) & ~segs.behind))
    ref_q = np.zeros((0, 2))
    if len(segs):
        c0, c1 = pr.clip(segs.p0), pr.clip(segs.p1)
        ref_p, ref_q = _along(pr, segs.p0, segs.p1, pr.pixels(c0)[0], pr.pixels(c1)[0], 1.0)
        ref_q = ref_q[seen(mesh, frame, ref_p, margin_px)]
    far = ~PixelSet(ref_q, size, slack_px).near(q, slack_px)
    return float(far.sum()), q[far]
