"""Chaining: visible (or hidden) pieces joined end to end into polylines.

1. **On the mesh**: ends of pieces of one kind and one visibility that share a
   node (:mod:`~toonshade.lines.features`) are joined. A node with two such
   ends joins them; at a junction (three or more, e.g. a cube's corner) the
   ends are paired greedily by the straightest continuation on screen and
   the rest end there.
2. **Across screen gaps**: open chain ends of one kind and visibility closer
   than ``gap`` output pixels are joined, best first by distance plus a
   penalty for turning (a join may turn by at most ``max_turn`` degrees
   unless the ends touch); ends farther apart, up to three gaps, are joined
   only where both lines head straight at each other (the dashes of one
   contour); a chain whose two ends meet is closed.
3. U-turn spurs (a stub that doubles back) are trimmed (:func:`trim_spurs`).
4. Polylines shorter than ``min_length`` pixels are dropped; so are creases
   shorter than :data:`CREASE_LENGTH` times that whose ends are both free
   (:func:`free_ends`, within the gap): the noise of a scan, each a pen lift.

Ordering the pieces of every chain is list ranking, done for all chains at
once by pointer jumping over the ends (O(n log n) numpy, no per-piece
Python); only junctions and gap candidates, which are few, are paired in a
Python loop.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .near import close_pairs, near_other
from .topology import CREASE
from .visibility import CUT_NODE, Pieces


#: creases shorter than this many ``min_length`` are dropped (see the module)
CREASE_LENGTH = 3.0


@dataclass(eq=False)
class Polylines:
    """Chained lines, packed: polyline i is rows ``offsets[i]:offsets[i+1]``."""

    q: np.ndarray           # (N, 2) output pixels, y down
    p: np.ndarray           # (N, 3) model space
    offsets: np.ndarray     # (M + 1,) int64
    kind: np.ndarray        # (M,) int8
    visible: np.ndarray     # (M,) bool
    element: np.ndarray     # (M,) int64: mesh element of the first piece
    closed: np.ndarray      # (M,) bool: last point repeats the first

    def __len__(self) -> int:
        return len(self.kind)

    def owner(self) -> np.ndarray:
        """(N,) the polyline of each point."""
        return np.repeat(np.arange(len(self)), np.diff(self.offsets))

    def without(self, drop: np.ndarray) -> "Polylines":
        """These polylines less the points where ``drop`` (N,) is True."""
        keep = ~drop
        kept = np.bincount(self.owner(), weights=keep, minlength=len(self)).astype(np.int64)
        return Polylines(self.q.compress(keep, axis=0), self.p.compress(keep, axis=0), _offsets(kept), self.kind,
                         self.visible, self.element, self.closed)

    def lengths(self) -> np.ndarray:
        """(M,) length in output pixels of each polyline."""
        if len(self.q) < 2:
            return np.zeros(len(self))
        cum = _arc(self.q)
        return cum[self.offsets[1:] - 1] - cum[self.offsets[:-1]]

    def take(self, index: np.ndarray) -> "Polylines":
        """The polylines at ``index`` (in that order)."""
        index = np.asarray(index, np.int64)
        count = self.offsets[index + 1] - self.offsets[index]
        rows = _ranges(self.offsets[index], count)
        return Polylines(self.q.take(rows, axis=0), self.p.take(rows, axis=0), _offsets(count),
                         self.kind[index], self.visible[index], self.element[index], self.closed[index])


def _arc(q: np.ndarray) -> np.ndarray:
    """(N,) arc length (pixels) from the first point to each point of ``q``
    (N, 2), across line boundaries (callers subtract each line's start).
    Column arithmetic: numpy's reductions over a length-2 axis are slow."""
    cum = np.zeros(len(q))
    if len(q) > 1:
        d = q[1:] - q[:-1]
        dx, dy = d[:, 0], d[:, 1]
        np.cumsum(np.sqrt(dx * dx + dy * dy), out=cum[1:])
    return cum


def _offsets(count: np.ndarray) -> np.ndarray:
    """(M + 1,) int64 offsets of lines of ``count`` points each."""
    out = np.zeros(len(count) + 1, np.int64)
    np.cumsum(count, out=out[1:])
    return out


def _pairs_of(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.stack([a, b], axis=1)`` for 1-D or 2-D ``a``, ``b``: rows a0, b0, a1,
    b1, ... (an end's partner is at index ^ 1), without np.stack's overhead."""
    out = np.empty((2 * len(a),) + a.shape[1:], np.result_type(a, b))
    out[0::2] = a
    out[1::2] = b
    return out


def _ranges(starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Concatenated aranges ``starts[i] .. starts[i] + counts[i]``."""
    total = int(counts.sum())
    if total == 0:
        return np.zeros(0, np.int64)
    first = np.cumsum(counts) - counts
    return np.repeat(starts - first, counts) + np.arange(total, dtype=np.int64)


# -- list ranking ----------------------------------------------------------------
def order_chains(link: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Order items joined end to end.

    ``link`` (2n,): item i has ends 2i (its start) and 2i+1 (its end);
    ``link[e]`` is the end joined to end e, or -1 (symmetric). Returns
    ``(item, reversed, chain, closed)``: the items in chain order
    (``reversed``: walked end to start), each item's chain number (0..C-1,
    consecutive) and per chain whether it is a cycle. Each chain is walked
    from its end such that its lowest-numbered item is walked forwards."""
    e_count = len(link)
    if e_count == 0:
        z = np.zeros(0, np.int64)
        return z, z.astype(bool), z, z.astype(bool)
    if e_count <= SMALL:
        return _order_walk(link)
    ent = np.arange(e_count, dtype=np.int64)
    # entering an item at end e, the item before left through link[e]: it was entered at link[e] ^ 1
    pred = np.where(link >= 0, link ^ 1, ent)
    root, r, cyc = _rank(pred, ent)
    cyc_e = np.flatnonzero(cyc)
    if 0 < len(cyc_e) <= SMALL_CYCLES:                  # cut each cycle at its lowest entry, walking it
        lk = link.tolist()
        seen = bytearray(e_count)                       # entries: each cycle is walked both ways
        at, heads, ranks = [], [], []
        for e0 in cyc_e.tolist():                       # ascending: a cycle's first entry met is its lowest
            if seen[e0]:
                continue
            walk = _walk(lk, e0)
            for e in walk:
                seen[e] = 1
            at += walk
            heads += [e0] * len(walk)
            ranks += range(len(walk))
        root, r = root.copy(), r.copy()
        root[at], r[at] = heads, ranks
    elif len(cyc_e):                                    # cut each cycle at its lowest entry
        m = ent.copy()
        q = pred.copy()
        for _ in range(_rounds(e_count)):
            m2 = np.minimum(m, m.take(q))
            if np.array_equal(m2, m):                   # no lower entry within reach: none further on
                break
            m = m2
            q = q.take(q)
        heads = np.unique(m[cyc])
        pred = pred.copy()
        pred[heads] = heads
        root, r, _ = _rank(pred, ent)
    item = ent >> 1
    low = np.full(e_count, e_count, np.int64)
    np.minimum.at(low, root, item)
    keep = np.flatnonzero(root == root.take(2 * low.take(root)))
    # in (root, rank) order: chains by root, each from its root on (ranks 0..L-1), no sort
    root_k = root.take(keep)
    per_root = np.bincount(root_k, minlength=e_count)
    first = np.cumsum(per_root) - per_root
    order = np.empty(len(keep), np.int64)
    order[first.take(root_k) + r.take(keep)] = keep
    sorted_root = root.take(order)
    new = np.ones(len(order), bool)
    new[1:] = sorted_root[1:] != sorted_root[:-1]
    roots = sorted_root[new]
    chain = np.cumsum(new) - 1
    closed = link.take(roots) >= 0
    return item.take(order), (order & 1).astype(bool), chain.astype(np.int64), closed


#: up to this many ends :func:`order_chains` walks the chains in Python (the
#: same result as the pointer jumping, whose ~60 numpy calls cost more there)
SMALL = 256
#: and up to this many entries on cycles it walks those (the rest it ranks)
SMALL_CYCLES = 4096


def _order_walk(link: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`order_chains` by walking each chain: from its lowest item's
    start back to a free end (a cycle: to that start again, where it is cut),
    then forwards; chains numbered as their first entries sort."""
    lk = link.tolist()
    seen = bytearray(len(lk) // 2)
    chains = []
    for low in range(len(seen)):               # the first item not yet seen is its chain's lowest
        if seen[low]:
            continue
        e = start = 2 * low
        while lk[e] >= 0:                      # back: the item before left through lk[e]
            e = lk[e] ^ 1
            if e == start:
                break                          # a cycle: cut at the lowest item's start
        walk = _walk(lk, e)
        for e in walk:
            seen[e >> 1] = 1
        chains.append((walk[0], walk))
    chains.sort()
    entries = np.array([e for _, walk in chains for e in walk], np.int64)
    chain = np.repeat(np.arange(len(chains), dtype=np.int64), [len(walk) for _, walk in chains])
    closed = np.array([lk[root] >= 0 for root, _ in chains], bool)
    return entries >> 1, (entries & 1).astype(bool), chain, closed


def _walk(lk: list, root: int) -> list:
    """The entries met walking forwards from entry ``root`` (``lk``: the link
    as a list) to a free end or back to ``root``."""
    walk, e = [], root
    while True:
        walk.append(e)
        e = lk[e ^ 1]                          # out through the other end, into the next item
        if e < 0 or e == root:
            return walk


def _rounds(n: int) -> int:
    """Pointer-jumping rounds that reach across any chain of ``n`` entries."""
    return max(1, int(math.ceil(math.log2(max(n, 2)))) + 1)


def _rank(pred: np.ndarray, ent: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """List ranking by pointer jumping: ``(root, rank, cyclic)`` of each entry,
    ``root`` the first entry of its list (``pred[root] == root``), ``rank`` its
    distance from it. Stops once no entry got nearer its root: each round
    doubles the reach, and a list holding an entry farther than the reach
    holds one just past it, so a round that finishes no entry finishes the
    lot. Entries on cycles never finish (``cyclic``; their root and rank are
    meaningless)."""
    p = pred.copy()
    r = (pred != ent).astype(np.int64)
    done = pred.take(p) == p
    count = int(np.count_nonzero(done))
    for _ in range(_rounds(len(ent))):
        if count == len(ent):
            break
        r = r + r.take(p)
        p = p.take(p)
        done = pred.take(p) == p
        new = int(np.count_nonzero(done))
        if new == count:
            break
        count = new
    return p, r, ~done


# -- 1. joins on the mesh --------------------------------------------------------
_PAIRS: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """``np.triu_indices(n, 1)``, kept per n (junctions have a few sizes)."""
    p = _PAIRS.get(n)
    if p is None:
        p = np.triu_indices(n, 1)
        if len(_PAIRS) < 64:
            _PAIRS[n] = p
    return p



def _group_order(node: np.ndarray, cls: np.ndarray) -> np.ndarray:
    """The order of a stable sort by (class, node): ends that may join side by
    side, each group in index order. Node ids below 2^32 (every mesh node; cut
    ends, at 2^60 and up, meet nothing) and classes below 8 pack with the
    index into one word for a plain sort (faster than an argsort); else an argsort."""
    n = len(node)
    if n == 0:
        return np.zeros(0, np.int64)
    bits = max(1, int(n - 1).bit_length())
    cut = node >= CUT_NODE
    mesh_top = int(node.max(initial=-1, where=~cut)) + 1
    # cut ends after the mesh's nodes, in their order (as their ids sort)
    packed = np.where(cut, node - CUT_NODE + mesh_top, node)
    if bits <= 29 and int(packed.max()) < (1 << 32):
        key = ((cls.astype(np.uint64) << np.uint64(61)) | (packed.astype(np.uint64) << np.uint64(bits))
               | np.arange(n, dtype=np.uint64))
        key.sort()
        return (key & np.uint64((1 << bits) - 1)).astype(np.int64)
    key = node.astype(np.uint64) | (cls.astype(np.uint64) << np.uint64(61))
    return np.argsort(key, kind="stable")


def link_on_mesh(pieces: Pieces) -> np.ndarray:
    """``link`` over the pieces' ends (see :func:`order_chains`): ends of one
    kind and visibility at one node joined; junctions paired straightest first."""
    n = len(pieces)
    link = np.full(2 * n, -1, np.int64)
    if n == 0:
        return link
    node = _pairs_of(pieces.node0, pieces.node1)
    cls = np.repeat(pieces.kind.astype(np.int64) * 2 + pieces.visible, 2)
    order = _group_order(node, cls)
    sn, sc = node.take(order), cls.take(order)
    new = np.ones(2 * n, bool)
    new[1:] = (sn[1:] != sn[:-1]) | (sc[1:] != sc[:-1])
    gstart = np.flatnonzero(new)
    gsize = np.diff(np.append(gstart, 2 * n))
    pair = gstart[gsize == 2]
    a, b = order[pair], order[pair + 1]
    link[a], link[b] = b, a
    big = np.flatnonzero(gsize > 2)
    if len(big):
        q = _pairs_of(pieces.q0, pieces.q1)
        away = q.take(np.arange(2 * n) ^ 1, axis=0) - q             # from the node into the piece
        away /= np.maximum(np.sqrt(away[:, 0] * away[:, 0] + away[:, 1] * away[:, 1]), 1e-12)[:, None]
        for g in big:
            ends = order[gstart[g]:gstart[g] + gsize[g]]
            d = away[ends] @ away[ends].T                            # -1: straight through
            i, j = _pairs(len(ends))
            used = set()
            for k in np.argsort(d[i, j], kind="stable"):
                ei, ej = int(ends[i[k]]), int(ends[j[k]])
                if ei in used or ej in used or (ei >> 1) == (ej >> 1):
                    continue
                used.update((ei, ej))
                link[ei], link[ej] = ej, ei
    return link


def assemble(pieces: Pieces, item: np.ndarray, rev: np.ndarray, chain: np.ndarray,
             closed: np.ndarray) -> Polylines:
    """Polylines from ordered pieces: each piece's start, then the last piece's end."""
    c = int(chain.max()) + 1 if len(chain) else 0
    # end 2i of piece i is its start, 2i + 1 its end: walked reversed, a piece starts at its end
    ends_q = _pairs_of(pieces.q0, pieces.q1)
    ends_p = _pairs_of(pieces.p0, pieces.p1)
    first_end = 2 * item + rev
    count = np.bincount(chain, minlength=c)
    last = np.cumsum(count) - 1                                      # ordered index of each chain's last piece
    # each point's end: the pieces' starts in order, one end point per chain after its last
    src = np.empty(len(item) + c, np.int64)
    src[np.arange(len(item)) + chain] = first_end
    src[last + np.arange(c) + 1] = first_end.take(last) ^ 1
    offsets = _offsets(count + 1)
    head = item.take(last - count + 1)
    return Polylines(ends_q.take(src, axis=0), ends_p.take(src, axis=0), offsets, pieces.kind.take(head),
                     pieces.visible.take(head), pieces.element.take(head), closed)


# -- 2. joins across gaps --------------------------------------------------------
def join_gaps(lines: Polylines, gap: float, max_turn: float = 60.0, probe: float = 3.0, reach: float = 3.0,
              far_turn: float = 30.0) -> Polylines:
    """Join open polylines whose ends (same kind and visibility) are within
    ``gap`` pixels; see the module. ``probe``: how far into a line (pixels)
    its end direction is measured. Ends up to ``reach`` times ``gap`` apart
    are joined too where both lines head straight at each other (each end's
    direction and the gap within ``far_turn`` degrees): the dashes of one
    contour broken by the surface's noise."""
    m = len(lines)
    if m == 0 or gap <= 0:
        return lines
    open_ = np.flatnonzero(~lines.closed)
    if len(open_) == 0:
        return lines
    off = lines.offsets
    s_row, e_row = off.take(open_), off.take(open_ + 1) - 1
    ends = _pairs_of(s_row, e_row)                                   # row of each end point
    pos = lines.q.take(ends, axis=0)
    # direction out of the line at each end, measured over about `probe` pixels
    cum = _arc(lines.q)
    at_s = np.clip(np.searchsorted(cum, cum.take(s_row) + probe, "left"), s_row + 1, e_row)
    at_e = np.clip(np.searchsorted(cum, cum.take(e_row) - probe, "right") - 1, s_row, e_row - 1)
    out = pos - lines.q.take(_pairs_of(at_s, at_e), axis=0)
    out /= np.maximum(np.sqrt(out[:, 0] * out[:, 0] + out[:, 1] * out[:, 1]), 1e-12)[:, None]
    cand = close_pairs(pos, reach * gap)
    if len(cand) == 0:
        return lines
    i, j = cand[:, 0].copy(), cand[:, 1].copy()
    li, lj = open_.take(i >> 1), open_.take(j >> 1)
    cls = lines.kind.astype(np.int64) * 2 + lines.visible
    length = cum.take(off[1:] - 1) - cum.take(off[:-1])             # lines.lengths(), from the sums above
    ok = cls.take(li) == cls.take(lj)
    ok &= (li != lj) | (length.take(li) > 4 * gap)
    v = pos.take(j, axis=0) - pos.take(i, axis=0)
    vx, vy = v[:, 0], v[:, 1]
    dist = np.sqrt(vx * vx + vy * vy)
    # turning: the line leaves end i along out[i] and enters j against out[j]
    oi, oj = out.take(i, axis=0), out.take(j, axis=0)
    turn = -(oi[:, 0] * oj[:, 0] + oi[:, 1] * oj[:, 1])              # 1: straight on
    cos_max = math.cos(math.radians(max_turn))
    touching = dist <= 0.5
    ok &= touching | (turn >= cos_max)
    with np.errstate(invalid="ignore", divide="ignore"):
        inv = np.where(dist > 0, 1.0 / np.maximum(dist, 1e-12), 0.0)
    along_i = np.where(dist > 0, (vx * oi[:, 0] + vy * oi[:, 1]) * inv, 1.0)
    along_j = np.where(dist > 0, -(vx * oj[:, 0] + vy * oj[:, 1]) * inv, 1.0)
    ok &= touching | (along_i > -0.2)                                # not back over the line itself
    # past `gap`, only a line going on straight across the gap (a dashed contour made whole)
    cos_far = math.cos(math.radians(far_turn))
    ok &= (dist <= gap) | ((turn >= cos_far) & (along_i >= cos_far) & (along_j >= cos_far))
    score = dist + gap * (1.0 - turn)
    keep = np.flatnonzero(ok)
    link_end = np.full(2 * m, -1, np.int64)
    used = set()
    line_end = _pairs_of(2 * open_, 2 * open_ + 1)                  # end number in `link_end` terms
    best = keep[np.argsort(score.take(keep), kind="stable")]
    ia, ja = [], []
    for a, b in zip(i.take(best).tolist(), j.take(best).tolist()):  # best first, each end once
        if a in used or b in used:
            continue
        used.add(a)
        used.add(b)
        ia.append(a)
        ja.append(b)
    if not ia:
        return lines
    ea, eb = line_end.take(ia), line_end.take(ja)
    link_end[ea], link_end[eb] = eb, ea
    item, rev, chain, closed = order_chains(link_end)
    count = off.take(item + 1) - off.take(item)
    first = np.cumsum(count) - count
    j_ = np.arange(int(count.sum()), dtype=np.int64) - np.repeat(first, count)
    rows = np.where(np.repeat(rev, count), np.repeat(off.take(item + 1) - 1, count) - j_,
                    np.repeat(off.take(item), count) + j_)
    per_chain = np.bincount(chain, weights=count, minlength=int(chain.max()) + 1).astype(np.int64)
    c = len(per_chain)
    # a chain that closed over a gap repeats its first point (closed lines took no part)
    close = closed
    head = np.cumsum(np.bincount(chain, minlength=c)) - np.bincount(chain, minlength=c)
    q, p = lines.q.take(rows, axis=0), lines.p.take(rows, axis=0)
    offsets = _offsets(per_chain)
    if close.any():
        extra = np.flatnonzero(close)
        at = offsets[extra + 1]
        q = np.insert(q, at, q[offsets[extra]], axis=0)
        p = np.insert(p, at, p[offsets[extra]], axis=0)
        per_chain = per_chain + close
        offsets = _offsets(per_chain)
    firsts = item.take(head)
    return Polylines(q, p, offsets, lines.kind.take(firsts), lines.visible.take(firsts), lines.element.take(firsts),
                     closed | lines.closed.take(firsts))


def dedupe_points(lines: Polylines, eps: float = 1e-3) -> Polylines:
    """Drop points within ``eps`` pixels of the one before them in a line
    (where two chains met end to end), keeping at least two per line."""
    n = len(lines.q)
    if n < 2:
        return lines
    dq = lines.q[1:] - lines.q[:-1]
    drop = np.zeros(n, bool)
    drop[1:] = np.sqrt(dq[:, 0] * dq[:, 0] + dq[:, 1] * dq[:, 1]) < eps
    drop[lines.offsets[:-1]] = False                                 # a line's first point stays
    if not drop.any():
        return lines
    line = lines.owner()
    kept = np.bincount(line, weights=~drop, minlength=len(lines)).astype(np.int64)
    thin = np.flatnonzero(kept < 2)
    if len(thin):                                                    # keep the last point of those
        drop[lines.offsets[thin + 1] - 1] = False
    return lines.without(drop)


def trim_spurs(lines: Polylines, length: float = 12.0, angle: float = 162.0, overlap: float = 0.5,
               rounds: int = 16) -> Polylines:
    """Remove U-turn spurs: an inner point where its line turns back by
    ``angle`` degrees or more, with a leg on either side at most ``length``
    pixels long whose far end lies within ``overlap`` pixels of the other
    leg (the line retraces itself, inside its own width), is dropped (its
    neighbours joined), round after round until none is left. (Where a
    contour meets the outline a stub often doubles back; a plotter would
    retrace it.)"""
    cos_max = math.cos(math.radians(angle))
    n = len(lines.q)
    if n < 3:
        return lines
    # the points as linked lists: a round re-tests only the neighbours of
    # what it dropped (a point's turn depends on its two neighbours alone)
    inner = _inner(lines)
    prev, nxt = np.arange(-1, n - 1), np.arange(1, n + 1)
    alive = np.ones(n, bool)
    cand = np.flatnonzero(inner)
    is_tip = np.zeros(n, bool)
    for _ in range(rounds):
        if len(cand) == 0:
            break
        tip = _spur_tips(lines.q, cand, prev.take(cand), nxt.take(cand), cos_max, length, overlap)
        if len(tip) == 0:
            break
        # never two neighbours in one round: the line between them would go too
        is_tip[tip] = True
        before = is_tip.take(prev.take(tip))
        is_tip[tip] = False
        left, tip = tip.compress(before), tip.compress(~before)
        p, x = prev.take(tip), nxt.take(tip)
        nxt[p], prev[x] = x, p
        alive[tip] = False
        cand = np.unique(np.concatenate([p, x, left]))
        cand = cand.compress(inner.take(cand))
    return lines if alive.all() else lines.without(~alive)


def _inner(lines: Polylines) -> np.ndarray:
    """(N,) bool: the points that are not a line's first or last."""
    inner = np.ones(len(lines.q), bool)
    inner[lines.offsets[:-1]] = False
    inner[lines.offsets[1:] - 1] = False
    return inner


def _spur_tips(q: np.ndarray, k: np.ndarray, before: np.ndarray, after: np.ndarray, cos_max: float,
               length: float, overlap: float) -> np.ndarray:
    """The inner points ``k`` (sorted), whose neighbours are ``before`` and
    ``after``, that are U-turn tips (:func:`trim_spurs`)."""
    qa, qk, qb = q.take(before, axis=0), q.take(k, axis=0), q.take(after, axis=0)
    din, dout = qk - qa, qb - qk
    a = np.sqrt(din[:, 0] * din[:, 0] + din[:, 1] * din[:, 1])
    b = np.sqrt(dout[:, 0] * dout[:, 0] + dout[:, 1] * dout[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = (din[:, 0] * dout[:, 0] + din[:, 1] * dout[:, 1]) / (a * b)
    # the legs must retrace each other: the short leg's far end within
    # `overlap` of the long leg's line (a slit in the outline is kept)
    short_a = a <= b
    far = np.where(short_a[:, None], qa, qb) - qk
    u = np.where(short_a[:, None], dout, -din)
    off = np.abs(far[:, 0] * u[:, 1] - far[:, 1] * u[:, 0]) / np.maximum(np.maximum(a, b), 1e-12)
    return k.compress((cos <= cos_max) & (np.minimum(a, b) <= length) & (off <= overlap))


def chain(pieces: Pieces, gap: float = 3.0, min_length: float = 8.0, max_turn: float = 60.0) -> Polylines:
    """Pieces -> polylines: joined on the mesh, then across gaps, spurs
    trimmed, short ones dropped."""
    link = link_on_mesh(pieces)
    item, rev, ch, closed = order_chains(link)
    lines = assemble(pieces, item, rev, ch, closed)
    lines = join_gaps(lines, gap, max_turn)
    lines = trim_spurs(dedupe_points(lines))
    if min_length > 0 and len(lines):
        length = lines.lengths()
        floor = np.full(len(lines), float(min_length))
        short = np.flatnonzero((lines.kind == CREASE) & (length < CREASE_LENGTH * min_length) & ~lines.closed)
        if len(short):
            alone = free_ends(lines, max(gap, 1.0), any_visibility=True).take(short, axis=0).all(axis=1)
            floor[short.compress(alone)] = CREASE_LENGTH * min_length
        lines = lines.take(np.flatnonzero(length >= floor))
    return lines


def free_ends(lines: Polylines, radius: float, any_visibility: bool = False) -> np.ndarray:
    """(M, 2) bool: whether each end of each open line touches no other line
    of the same visibility (``any_visibility``: no other line at all) within
    ``radius`` pixels."""
    m = len(lines)
    free = np.ones((m, 2), bool)
    free[lines.closed] = False
    if m < 2:
        return free
    line = lines.owner()
    ends = np.stack([lines.offsets[:-1], lines.offsets[1:] - 1], axis=1).reshape(-1)
    group = np.zeros(m, bool) if any_visibility else lines.visible
    end_group = np.repeat(group, 2)
    for g in (True, False):
        rows = np.flatnonzero(group.take(line) == g)
        mine = np.flatnonzero(end_group == g)
        if len(rows) == 0 or len(mine) == 0:
            continue
        at = ends.take(mine)
        touches = near_other(lines.q.take(at, axis=0), line.take(at), lines.q.take(rows, axis=0), line.take(rows),
                             radius)
        free.reshape(-1)[mine] &= ~touches
    return free
