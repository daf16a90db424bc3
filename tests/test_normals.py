"""Smooth normals with a crease angle (toonshade.mesh.normals) against a
brute-force reference written from the definition, and the welding and
component helpers they are built on."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

import toonshade
from toonshade.mesh import corners, normals
from toonshade.mesh.normals import fan_normals, lowest_in_component, with_smooth_normals


# --- the reference: the definition, one corner at a time -------------------

def reference_fans(positions, faces, angle_deg):
    """Fans of corners, written from the definition: corners at one position
    are in one fan when their faces share an edge through it whose faces are
    within the crease angle (any two faces of an edge of 3+ faces), and so on;
    a position all of whose edges are such edges of exactly two faces is one
    fan. Returns (fan label per corner, normal per corner)."""
    positions = np.asarray(positions, dtype=np.float32)
    faces = np.asarray(faces).reshape(-1, 3)
    key = {}
    vid = np.array([key.setdefault(tuple(positions[i].tolist()), len(key)) for i in faces.reshape(-1)]).reshape(-1, 3)
    p64 = positions.astype(np.float64)
    cross = np.array([np.cross(p64[f[1]] - p64[f[0]], p64[f[2]] - p64[f[0]]) for f in faces])
    length = np.linalg.norm(cross, axis=1)
    unit = np.where(length[:, None] > 0, cross / np.where(length > 0, length, 1)[:, None], 0.0)
    cos_limit = np.cos(np.radians(min(angle_deg, 180.0)))
    edges = {}
    for f, tri in enumerate(vid):
        for k in range(3):
            a, b = int(tri[k]), int(tri[(k + 1) % 3])
            edges.setdefault((min(a, b), max(a, b)), []).append(f)
    parent = list(range(3 * len(faces)))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def union(x, y):
        parent[find(x)] = find(y)

    def corner_at(face, v):
        return [3 * face + k for k in range(3) if vid[face][k] == v]

    smooth_only = {}
    for (a, b), fs in edges.items():
        pairs_smooth = False
        for f, g in itertools.combinations(fs, 2):
            if f != g and a != b and unit[f] @ unit[g] >= cos_limit - 1e-9:
                pairs_smooth = True
                for v in (a, b):
                    for c in corner_at(f, v):
                        for d in corner_at(g, v):
                            union(c, d)
        ok = len(fs) == 2 and pairs_smooth
        for v in (a, b):
            smooth_only[v] = smooth_only.get(v, True) and ok
    for v, ok in smooth_only.items():
        if ok:
            cs = np.flatnonzero(vid.reshape(-1) == v)
            for c in cs[1:]:
                union(int(cs[0]), int(c))
    label = np.array([find(c) for c in range(3 * len(faces))])
    normal = np.zeros((len(label), 3))
    for fan in np.unique(label):
        cs = np.flatnonzero(label == fan)
        acc = cross[cs // 3].sum(axis=0)
        n = acc / np.linalg.norm(acc) if np.linalg.norm(acc) > 0 else unit[cs[0] // 3]
        normal[cs] = n
    return label, normal


def same_partition(a, b) -> bool:
    pairs = set(zip(np.asarray(a).tolist(), np.asarray(b).tolist()))
    return len(pairs) == len(set(a.tolist())) == len(set(b.tolist()))


def check(positions, faces, angle_deg):
    ref_label, ref_normal = reference_fans(positions, faces, angle_deg)
    group, fan_normal = fan_normals(np.asarray(positions, np.float32), np.asarray(faces), np.radians(angle_deg))
    assert same_partition(group, ref_label), f"fans differ at {angle_deg} degrees"
    assert np.allclose(fan_normal[group], ref_normal, atol=1e-5)
    if angle_deg < 180:                                                # fans in the order of their first corner
        first = np.unique(group, return_index=True)[1]
        assert np.all(np.diff(first) > 0)
    return group


# --- meshes -----------------------------------------------------------------

def cube():
    v = np.array(list(itertools.product([-1, 1], repeat=3)), dtype=np.float32)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return v, np.array([t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))])


def bumpy_sphere(n=10, seed=0):
    rng = np.random.default_rng(seed)
    th, ph = np.meshgrid(np.linspace(0.2, np.pi - 0.2, n), np.linspace(0, 2 * np.pi, 2 * n, endpoint=False), indexing="ij")
    r = 1 + 0.15 * rng.standard_normal(th.shape)
    v = np.stack([r * np.sin(th) * np.cos(ph), r * np.cos(th), r * np.sin(th) * np.sin(ph)], -1).reshape(-1, 3)
    m = 2 * n
    faces = []
    for i in range(n - 1):
        for j in range(m):
            a, b, c, d = i * m + j, i * m + (j + 1) % m, (i + 1) * m + (j + 1) % m, (i + 1) * m + j
            faces += [(a, b, c), (a, c, d)]
    return v.astype(np.float32), np.array(faces)                      # open at both poles: boundaries


def cone(apex, base_y, n=8, flip=False):
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.stack([np.cos(ang), np.full(n, base_y), np.sin(ang)], -1)
    v = np.vstack([apex, ring]).astype(np.float32)
    faces = [(0, 1 + (j + 1) % n, 1 + j) if not flip else (0, 1 + j, 1 + (j + 1) % n) for j in range(n)]
    return v, np.array(faces)


def unindexed(v, f):
    v = np.asarray(v, np.float32)[np.asarray(f).reshape(-1)]
    return v, np.arange(len(v)).reshape(-1, 3)


# --- tests --------------------------------------------------------------------

@pytest.mark.parametrize("angle", [1.0, 30.0, 60.0, 100.0, 180.0])
def test_cube_fans_match_the_definition(angle):
    v, f = cube()
    group = check(v, f, angle)
    fans = len(np.unique(group))
    assert fans == (24 if angle < 90 else 8)


@pytest.mark.parametrize("angle", [5.0, 20.0, 40.0, 89.0, 150.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_bumpy_open_surface_matches_the_definition(angle, seed):
    v, f = bumpy_sphere(seed=seed)
    check(v, f, angle)
    check(*unindexed(v, f), angle)                                     # welded by value: same fans


def test_duplicate_face_on_an_edge_of_three_faces():
    v, f = bumpy_sphere(n=6)
    f = np.vstack([f, f[[7]][:, [1, 2, 0]]])                           # face 7 again, rotated: edges of 3 faces
    for angle in (10.0, 40.0, 170.0):
        check(v, f, angle)


def crossing_sheets():
    """Two flat hexagonal fans around one point, in the y = 0 and z = 0
    planes: they share the spokes to (1, 0, 0) and (-1, 0, 0), each an edge
    of four faces, and their faces are listed interleaved (A, B, A, B...)."""
    ang = np.radians(np.arange(6) * 60.0)
    ring_a = np.stack([np.cos(ang), np.zeros(6), np.sin(ang)], -1)
    ring_b = np.stack([np.cos(ang), np.sin(ang), np.zeros(6)], -1)
    v = np.vstack([[0, 0, 0], ring_a, ring_b]).astype(np.float32)
    fa = [(0, 1 + (k + 1) % 6, 1 + k) for k in range(6)]
    fb = [(0, 7 + k, 7 + (k + 1) % 6) for k in range(6)]
    return v, np.array([f for pair in zip(fa, fb) for f in pair])


def test_sheets_crossing_on_edges_of_four_faces_keep_their_own_normals():
    v, f = crossing_sheets()
    group = check(v, f, 40.0)
    centre = [c for c in range(3 * len(f)) if f.reshape(-1)[c] == 0]
    assert len(np.unique(group[centre])) == 2                          # one fan per sheet at the centre
    normals_at_centre = fan_normals(v, f, np.radians(40.0))[1][np.unique(group[centre])]
    assert np.allclose(np.abs(normals_at_centre), [[0, 1, 0], [0, 0, 1]], atol=1e-6) or \
        np.allclose(np.abs(normals_at_centre), [[0, 0, 1], [0, 1, 0]], atol=1e-6)
    check(*unindexed(v, f), 40.0)
    check(v, f, 120.0)                                                 # both sheets one fan


def test_bowtie_vertex_is_one_fan_and_a_creased_one_is_two():
    v1, f1 = cone([0, 1, 0], 0.0)
    v2, f2 = cone([0, 1, 0], 2.0, flip=True)                          # a second cone on the same apex
    v = np.vstack([v1, v2])
    f = np.vstack([f1, f2 + len(v1)])
    group = check(v, f, 170.0)
    apex = [c for c in range(3 * len(f)) if np.allclose(v[f.reshape(-1)[c]], [0, 1, 0])]
    assert len(np.unique(group[apex])) == 1                            # only smooth edges at the apex
    group = check(v, f, 30.0)                                          # sharp ring edges: each face its own
    assert len(np.unique(group[apex])) == len(apex)


def test_inconsistently_wound_neighbour_still_joins_its_fan():
    v, f = bumpy_sphere(n=6)
    f = f.copy()
    f[3] = f[3][::-1]                                                  # one face wound the other way
    check(v, f, 179.0)


def test_the_argsort_path_gives_the_same_fans(monkeypatch):
    v, f = bumpy_sphere(seed=3)
    packed, _ = fan_normals(v, f, np.radians(40.0))
    monkeypatch.setattr(normals, "_PACK_BITS", 0)                      # edge keys too wide to pack
    plain, _ = fan_normals(v, f, np.radians(40.0))
    assert np.array_equal(packed, plain)


def test_with_smooth_normals_keeps_uv_seams_and_attributes():
    v, f = bumpy_sphere(n=6)
    uv = np.random.default_rng(0).random((len(v), 2)).astype(np.float32)
    mesh = toonshade.Mesh(positions=v, indices=f, uv_layers=[uv])
    out = with_smooth_normals(mesh, 180.0)
    assert out.triangle_count == mesh.triangle_count
    corner_old, corner_new = mesh.indices.reshape(-1), out.indices.reshape(-1)
    assert np.array_equal(out.positions[corner_new], mesh.positions[corner_old])
    assert np.array_equal(out.uv_layers[0][corner_new], uv[corner_old])
    assert np.allclose(np.linalg.norm(out.normals, axis=1), 1, atol=1e-5)


def test_value_ids_numbers_rows_by_value():
    rng = np.random.default_rng(5)
    base = rng.normal(size=(40, 3)).astype(np.float32)
    base[3] = [0.0, -0.0, 0.0]
    rows = base[rng.integers(0, 40, 500)]
    rows[1] = [-0.0, 0.0, -0.0]                                        # equal to base[3]
    ids, count = corners.value_ids(rows)
    _, ref = np.unique(rows + np.float32(0), axis=0, return_inverse=True)
    assert count == len(np.unique(ref)) and same_partition(ids, ref.reshape(-1))
    assert ids[1] == ids[np.flatnonzero((rows == base[3]).all(axis=1))[0]]


def test_value_ids_resolves_hash_clashes_exactly(monkeypatch):
    rng = np.random.default_rng(6)
    rows = rng.integers(0, 4, (300, 3)).astype(np.float32)
    _, ref = np.unique(rows, axis=0, return_inverse=True)
    monkeypatch.setattr(corners, "_hash", lambda rows: np.zeros(len(rows), dtype=np.uint64))
    ids, count = corners.value_ids(rows)                               # every row the same hash
    assert count == len(np.unique(ref)) and same_partition(ids, ref.reshape(-1))
    ids, count = corners.row_ids(rows.astype(np.int64))
    assert count == len(np.unique(ref)) and same_partition(ids, ref.reshape(-1))


def test_lowest_in_component_matches_scipy():
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    rng = np.random.default_rng(7)
    for n, links in ((1, 0), (10, 0), (50, 30), (400, 380), (2000, 1500)):
        u, v = rng.integers(0, n, links), rng.integers(0, n, links)
        chain = np.arange(n - 1)[::-1]                                 # a long path, numbered backwards
        if n > 100:
            u, v = np.concatenate([u, chain]), np.concatenate([v, chain + 1])
        low = lowest_in_component(n, u, v)
        _, comp = connected_components(coo_matrix((np.ones(len(u)), (u, v)), shape=(n, n)), directed=False)
        assert same_partition(low, comp)
        assert np.all(low <= np.arange(n)) and np.all(low[low] == low)
        first = np.full(comp.max() + 1, n)
        np.minimum.at(first, comp, np.arange(n))
        assert np.array_equal(low, first[comp])


def test_one_triangle_many_times_stays_small():
    """A hostile file: the same two triangles 10,000 times (every edge has
    20,000 faces). The pairs examined stay linear in the corners: memory is
    bounded, and the result is still the definition's for short runs."""
    import tracemalloc
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=np.float32)
    f = np.tile(np.array([[0, 1, 2], [1, 3, 2]]), (10_000, 1))
    tracemalloc.start()
    try:
        group, fan_normal = fan_normals(v, f, np.radians(40.0))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 64 * 2 ** 20, f"{peak / 2 ** 20:.0f} MB for 20,000 triangles"
    assert np.allclose(np.abs(fan_normal[group][:, 2]), 1)
    mesh = toonshade.Mesh(positions=v, indices=f)
    assert with_smooth_normals(mesh, 40.0).triangle_count == 20_000


# --- tone normals: relaxed over the fans, faceted files smoothed --------------

def _noisy_sphere(seed=0, subdivisions=4, noise=0.02):
    import trimesh
    s = trimesh.creation.icosphere(subdivisions)
    v = np.asarray(s.vertices, np.float64)
    v *= (1.0 + noise * np.random.default_rng(seed).standard_normal(len(v)))[:, None]
    return v.astype(np.float32), np.asarray(s.faces)


def test_relaxed_normals_follow_the_shape_not_the_noise():
    """A scanned-like sphere (radial noise): the loaded normals lie closer to
    the sphere's own than the fans' area-weighted means do."""
    v, f = _noisy_sphere()
    mesh = toonshade.Mesh(positions=v, indices=f)
    raw = with_smooth_normals(mesh, 180.0)
    steps = normals.RELAX_STEPS
    assert steps > 0
    try:
        normals.RELAX_STEPS = 0
        plain = with_smooth_normals(mesh, 180.0)
    finally:
        normals.RELAX_STEPS = steps

    def error(m):
        truth = m.positions / np.linalg.norm(m.positions, axis=1, keepdims=True)
        return np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", m.normals, truth), -1, 1))).mean()
    assert error(raw) < 0.6 * error(plain), (error(raw), error(plain))


def test_relaxing_never_crosses_a_crease():
    import trimesh
    box = trimesh.creation.box((1, 2, 3))
    out = with_smooth_normals(toonshade.Mesh(positions=box.vertices, indices=box.faces), 40.0)
    face_n = np.asarray(box.face_normals)
    corner_n = out.normals[out.indices.reshape(-1)].reshape(-1, 3, 3)
    assert np.allclose(corner_n, face_n[:, None, :], atol=1e-6)      # every corner keeps its face's normal


def test_a_faceted_file_is_smoothed_by_auto_and_kept_by_file(tmp_path):
    """An OBJ whose normals are its faces' own (a CAD export's flat shading)
    says nothing of the surface: auto smooths it at the crease angle, as a
    file without normals; --normals file keeps the facets."""
    import trimesh
    c = trimesh.creation.cylinder(radius=1.0, height=4.0, sections=24)
    lines = [f"v {x} {y} {z}" for x, y, z in c.vertices]
    lines += [f"vn {x} {y} {z}" for x, y, z in c.face_normals]
    lines += [f"f {a + 1}//{k + 1} {b + 1}//{k + 1} {d + 1}//{k + 1}" for k, (a, b, d) in enumerate(c.faces)]
    path = tmp_path / "faceted.obj"
    path.write_text("\n".join(lines) + "\n")
    auto = toonshade.load(path, up="z")
    kept = toonshade.load(path, normals="file", up="z")
    assert normals.faceted(kept) and not normals.faceted(auto)
    assert not auto.normals_from_file and kept.normals_from_file
    def off_radial(m):                                                # degrees from the mantle's own normal, per corner
        c = m.indices.reshape(-1)
        n, p = m.normals[c], m.positions[c]
        side = np.abs(n[:, 1]) < 0.5                                  # the mantle (the caps stay flat: 90 degrees)
        r = p[side][:, [0, 2]] / np.linalg.norm(p[side][:, [0, 2]], axis=1, keepdims=True)
        cos = (n[side][:, [0, 2]] * r).sum(axis=1) / np.linalg.norm(n[side][:, [0, 2]], axis=1)
        return np.degrees(np.arccos(np.clip(cos, -1, 1))), n[~side]
    smooth_err, caps = off_radial(auto)
    facet_err, _ = off_radial(kept)
    assert facet_err.max() > 7.0                                      # half a 15-degree facet at its corners
    assert smooth_err.max() < 4.0, smooth_err.max()                   # smooth round the cylinder
    assert np.allclose(np.abs(caps[:, 1]), 1.0, atol=1e-5)
    smooth_file = tmp_path / "smooth.obj"
    vn = np.asarray(c.vertex_normals)
    smooth_file.write_text("\n".join([f"v {x} {y} {z}" for x, y, z in c.vertices]
                                     + [f"vn {x} {y} {z}" for x, y, z in vn]
                                     + [f"f {a + 1}//{a + 1} {b + 1}//{b + 1} {d + 1}//{d + 1}" for a, b, d in c.faces])
                           + "\n")
    own = toonshade.load(smooth_file, up="z")
    assert own.normals_from_file and not normals.faceted(own)        # a file's own smoothing is kept
