"""Small generated meshes for the line engine's tests (exact expectations)."""
from __future__ import annotations

import numpy as np

from toonshade.mesh.mesh import Mesh


def sphere(radius: float = 1.0, rings: int = 48, segments: int = 96, split_seam: bool = True) -> Mesh:
    """A UV sphere. With ``split_seam`` the seam's vertices are duplicated
    (as a UV-mapped export has them) so welding must join them."""
    cols = segments + 1 if split_seam else segments
    theta = np.linspace(0, np.pi, rings + 1)
    phi = np.linspace(0, 2 * np.pi, segments + 1)[:cols]
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    pos = np.stack([np.sin(th) * np.cos(ph), np.cos(th), -np.sin(th) * np.sin(ph)], axis=-1).reshape(-1, 3)
    pos = pos * radius
    grid = pos.reshape(rings + 1, cols, 3)
    grid[0] = (0.0, radius, 0.0)                       # poles and seam exactly shared, as exported
    grid[-1] = (0.0, -radius, 0.0)
    if split_seam:
        grid[:, -1] = grid[:, 0]
    idx = []
    for i in range(rings):
        for j in range(segments):
            a = i * cols + j
            b = i * cols + (j + 1) % cols
            c = (i + 1) * cols + j
            d = (i + 1) * cols + (j + 1) % cols
            if i != 0:
                idx.append((a, c, b))
            if i != rings - 1:
                idx.append((b, c, d))
    pos = pos.astype(np.float32)
    normals = pos / np.linalg.norm(pos, axis=1, keepdims=True)
    return Mesh(positions=pos, indices=np.array(idx, np.uint32), normals=normals, name="sphere")


def cube(size: float = 1.0, split: bool = True) -> Mesh:
    """An axis-aligned cube centred at the origin; ``split``: 24 vertices (flat
    normals per face, as exported), else 8 shared vertices."""
    h = size / 2
    faces = [((1, 0, 0), (0, 1, 0), (0, 0, 1)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
             ((0, 1, 0), (0, 0, 1), (1, 0, 0)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
             ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (0, 1, 0), (1, 0, 0))]
    pos, nrm, idx = [], [], []
    for n, u, v in faces:
        n, u, v = (np.array(x, float) for x in (n, u, v))
        base = len(pos)
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append((n + su * u + sv * v) * h)
            nrm.append(n)
        idx += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    pos = np.array(pos, np.float32)
    idx = np.array(idx, np.uint32)
    if not split:
        uniq, inv = np.unique(pos, axis=0, return_inverse=True)
        return Mesh(positions=uniq, indices=inv.reshape(-1)[idx], name="cube")
    return Mesh(positions=pos, indices=idx, normals=np.array(nrm, np.float32), name="cube")


def grid(n: int = 8, size: float = 2.0, material_split: bool = False) -> Mesh:
    """An open n x n grid of squares in the xy plane (facing +z); with
    ``material_split`` the left half is material 0, the right half 1."""
    xs = np.linspace(-size / 2, size / 2, n + 1)
    x, y = np.meshgrid(xs, xs, indexing="xy")
    pos = np.stack([x, y, np.zeros_like(x)], axis=-1).reshape(-1, 3).astype(np.float32)
    idx, mids = [], []
    for i in range(n):
        for j in range(n):
            a = i * (n + 1) + j
            b, c, d = a + 1, a + n + 1, a + n + 2
            idx += [(a, b, d), (a, d, c)]
            mids += [int(j >= n // 2)] * 2
    return Mesh(positions=pos, indices=np.array(idx, np.uint32),
                material_ids=np.array(mids, np.int32) if material_split else None, name="grid")


def big_sphere(triangles: int = 1_000_000) -> Mesh:
    """A UV sphere of about ``triangles`` triangles, bumped so it has inner contours."""
    rings = int(np.sqrt(triangles / 4))
    segments = 2 * rings
    m = sphere(1.0, rings, segments, split_seam=False)
    p = m.positions.astype(np.float64)
    bump = 1.0 + 0.08 * np.sin(5 * np.arctan2(p[:, 2], p[:, 0])) * np.sin(4 * np.arccos(np.clip(p[:, 1], -1, 1)))
    return Mesh(positions=(p * bump[:, None]).astype(np.float32), indices=m.indices, name="bumpy_sphere")


def icosahedron(radius: float = 1.0, subdivide: int = 0, bumps: float = 0.0, seed: int = 0) -> Mesh:
    """An icosahedron (``subdivide`` times split in four and pushed to the
    sphere; ``bumps``: radial noise of that share), shared vertices and no
    normals: the coarse, smooth-shaded case (its dihedral angles, 42 degrees
    and less, are under the crease angle)."""
    t = (1.0 + 5 ** 0.5) / 2.0
    pos = np.array([(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
                    (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)], float)
    faces = np.array([(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
                      (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
                      (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)])
    pos = list(pos / np.linalg.norm(pos, axis=1, keepdims=True))
    for _ in range(subdivide):
        mid: dict = {}

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                m = pos[a] + pos[b]
                pos.append(m / np.linalg.norm(m))
                mid[key] = len(pos) - 1
            return mid[key]
        new = []
        for a, b, c in faces:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = np.array(new)
    pos = np.array(pos)
    if bumps:
        pos *= 1.0 + bumps * np.random.default_rng(seed).uniform(-1, 1, (len(pos), 1))
    return Mesh(positions=(pos * radius).astype(np.float32), indices=faces.astype(np.uint32), name="icosahedron",
                normals_from_file=False)


def cylinder(segments: int = 12, radius: float = 0.6, height: float = 2.0, caps: bool = True) -> Mesh:
    """A ``segments``-sided cylinder along y with shared vertices (its side
    smooth-shaded, the caps' rims creases) and no normals."""
    a = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([radius * np.cos(a), np.zeros(segments), -radius * np.sin(a)], axis=1)
    top, bottom = ring + (0, height / 2, 0), ring - (0, height / 2, 0)
    pos = [*bottom, *top]
    idx = []
    for i in range(segments):
        j = (i + 1) % segments
        idx += [(i, j, segments + j), (i, segments + j, segments + i)]
    if caps:
        pos += [(0, -height / 2, 0), (0, height / 2, 0)]
        cb, ct = 2 * segments, 2 * segments + 1
        for i in range(segments):
            j = (i + 1) % segments
            idx += [(cb, j, i), (ct, segments + i, segments + j)]
    return Mesh(positions=np.array(pos, np.float32), indices=np.array(idx, np.uint32), name="cylinder",
                normals_from_file=False)


#: the generated coarse meshes of the outline checks (tests/lines/test_outline.py, bench/outline.py)
COARSE = {"icosahedron": lambda: icosahedron(), "ico-bumpy": lambda: icosahedron(subdivide=1, bumps=0.12),
          "cylinder12": lambda: cylinder(12), "octagon-prism": lambda: cylinder(8, caps=True)}


def with_auto_normals(mesh: Mesh) -> Mesh:
    """``mesh`` with the normals `load(normals="auto")` gives a file without them."""
    from toonshade.mesh.load import AUTO_CREASE_ANGLE
    from toonshade.mesh.normals import with_smooth_normals
    return with_smooth_normals(mesh, AUTO_CREASE_ANGLE)


def coarse(name: str) -> Mesh:
    """``COARSE[name]`` with the normals `load(normals="auto")` gives a file without them."""
    return with_auto_normals(COARSE[name]())
