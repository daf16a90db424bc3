"""Build the example models the package ships (run once; the output is committed).

    python -m toonshade.examples.generate [--teapot PATH/teapot.stl]

``torus_knot.obj`` is generated from scratch. ``teapot.obj`` is made from the
public-domain Utah teapot STL (``../shared/models/classic/teapot.stl``): turned
from Z up to Y up, centred, scaled to fit a 2-unit box, vertices welded and
normals smoothed with a 40 degree crease angle. ``spot.obj`` is Keenan Crane's
cow turned to face the default camera, with smooth normals and an ``mtllib``
line so that its texture comes with it.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent / "models"


def torus_knot(p: int = 2, q: int = 3, segments: int = 192, sides: int = 20,
               radius: float = 1.0, tube: float = 0.16):
    """A (p, q) torus knot tube. Returns positions (V,3), normals (V,3),
    uvs (V,2) and triangles (F,3) with counter-clockwise outward faces.
    The grid has a seam row and column (duplicated vertices) so UVs run 0..1."""
    t = np.linspace(0.0, 2.0 * np.pi, segments + 1)

    def curve(t):
        r = radius * (2.5 + np.cos(q * t)) / 3.5
        # in the XY plane, so that it faces a camera on +Z
        return np.stack([r * np.cos(p * t), r * np.sin(p * t), -radius * np.sin(q * t) / 3.5], axis=-1)

    centre = curve(t)
    tangent = curve(t + 1e-4) - curve(t - 1e-4)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    # a frame that rotates smoothly: project a fixed helper off the tangent
    helper = centre / np.linalg.norm(centre, axis=1, keepdims=True)
    normal = helper - (helper * tangent).sum(axis=1, keepdims=True) * tangent
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    binormal = np.cross(tangent, normal)
    a = np.linspace(0.0, 2.0 * np.pi, sides + 1)
    ring = (np.cos(a)[None, :, None] * normal[:, None, :]
            + np.sin(a)[None, :, None] * binormal[:, None, :])          # (S+1, R+1, 3)
    positions = centre[:, None, :] + tube * ring
    normals = ring
    u, v = np.meshgrid(np.linspace(0, 1, segments + 1), np.linspace(0, 1, sides + 1), indexing="ij")
    uvs = np.stack([u * 4.0, v], axis=-1)                # a texture repeats 4 times along the knot
    grid = np.arange((segments + 1) * (sides + 1)).reshape(segments + 1, sides + 1)
    a0, a1 = grid[:-1, :-1], grid[1:, :-1]
    b0, b1 = grid[:-1, 1:], grid[1:, 1:]
    tris = np.concatenate([np.stack([a0, b0, a1], -1).reshape(-1, 3),
                           np.stack([b0, b1, a1], -1).reshape(-1, 3)])
    # interleave so the two triangles of each quad stay together
    quads = segments * sides
    tris = tris.reshape(2, quads, 3).transpose(1, 0, 2).reshape(-1, 3)
    # make the winding face outward
    pos = positions.reshape(-1, 3)
    nrm = normals.reshape(-1, 3)
    face_n = np.cross(pos[tris[:, 1]] - pos[tris[:, 0]], pos[tris[:, 2]] - pos[tris[:, 0]])
    if (face_n * nrm[tris].mean(axis=1)).sum() < 0:
        tris = tris[:, ::-1]
    return pos, nrm, uvs.reshape(-1, 2), tris


def write_obj(path: Path, positions, faces, normals=None, uvs=None, normal_faces=None,
              header: str = "", mtllib: str | None = None, material: str | None = None) -> None:
    """Write an OBJ. ``faces`` index positions (and uvs/normals alike);
    ``normal_faces`` gives separate normal indices (f v//vn)."""
    lines = [f"# {line}" for line in header.splitlines()]
    if mtllib:
        lines.append(f"mtllib {mtllib}")
    lines += [f"v {x:.6g} {y:.6g} {z:.6g}" for x, y, z in positions]
    if uvs is not None:
        lines += [f"vt {u:.6g} {v:.6g}" for u, v in uvs]
    if normals is not None:
        lines += [f"vn {x:.5f} {y:.5f} {z:.5f}" for x, y, z in normals]
    if material:
        lines.append(f"usemtl {material}")
    f = np.asarray(faces) + 1
    nf = (np.asarray(normal_faces) + 1) if normal_faces is not None else f
    for tri, ntri in zip(f, nf):
        if uvs is not None and normals is not None:
            lines.append("f " + " ".join(f"{a}/{a}/{n}" for a, n in zip(tri, ntri)))
        elif normals is not None:
            lines.append("f " + " ".join(f"{a}//{n}" for a, n in zip(tri, ntri)))
        elif uvs is not None:
            lines.append("f " + " ".join(f"{a}/{a}" for a in tri))
        else:
            lines.append("f " + " ".join(str(a) for a in tri))
    path.write_text("\n".join(lines) + "\n")


def teapot(stl: Path, crease_degrees: float = 40.0):
    """The Utah teapot STL, Y up, centred, welded, with crease-angle normals.
    Returns positions, faces, normals, normal_faces."""
    import trimesh
    from ..mesh.normals import smooth_normals
    mesh = trimesh.load(stl, file_type="stl", process=False)
    v = np.asarray(mesh.vertices, dtype=np.float64)
    v = np.stack([v[:, 0], v[:, 2], -v[:, 1]], axis=1)        # Z up -> Y up (rotation about X)
    lo, hi = v.min(axis=0), v.max(axis=0)
    v = (v - (lo + hi) / 2.0) * (2.0 / (hi - lo).max())
    v = np.round(v, 5)
    positions, inverse = np.unique(v, axis=0, return_inverse=True)
    faces = inverse.reshape(-1)[np.asarray(mesh.faces).reshape(-1)].reshape(-1, 3)
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    faces = faces[keep]
    corner_n = smooth_normals(positions, faces, np.radians(crease_degrees)).reshape(-1, 3)
    corner_n = np.round(corner_n, 4)
    normals, n_inverse = np.unique(corner_n, axis=0, return_inverse=True)
    return positions, faces, normals, n_inverse.reshape(-1, 3)


def spot(obj: Path, texture: Path, turn_degrees: float = 150.0) -> None:
    """Keenan Crane's spot.obj, turned about Y so that it faces the default
    camera (on +Z) at three-quarters, with smooth vertex normals (the surface
    is a subdivision surface without creases) and an mtllib for its texture.
    Vertex, UV and face order are the file's."""
    from ..mesh.normals import smooth_normals
    v, vt, faces = [], [], []
    for line in obj.read_text().splitlines():
        parts = line.split()
        if parts and parts[0] == "v":
            v.append([float(x) for x in parts[1:4]])
        elif parts and parts[0] == "vt":
            vt.append([float(x) for x in parts[1:3]])
        elif parts and parts[0] == "f":
            faces.append([[int(i) - 1 for i in corner.split("/")[:2]] for corner in parts[1:]])
    positions = np.asarray(v)
    a = np.radians(turn_degrees)
    rotation = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    positions = positions @ rotation.T
    corners = np.asarray(faces)                                  # (F, 3, 2): position, uv
    tris = corners[:, :, 0]
    corner_n = smooth_normals(positions, tris).reshape(-1, 3)    # the same at every corner of a position
    normals = np.zeros_like(positions)
    normals[tris.reshape(-1)] = corner_n
    lines = ["# Spot, by Keenan Crane (public domain).",
             f"# Turned {turn_degrees:g} degrees about Y, smooth normals added, by toonshade.examples.generate.",
             "mtllib spot.mtl"]
    lines += [f"v {x:.6g} {y:.6g} {z:.6g}" for x, y, z in positions]
    lines += [f"vt {s:.6g} {t:.6g}" for s, t in vt]
    lines += [f"vn {x:.5f} {y:.5f} {z:.5f}" for x, y, z in normals]
    lines.append("usemtl spot")
    lines += ["f " + " ".join(f"{p + 1}/{t + 1}/{p + 1}" for p, t in face) for face in corners]
    (OUT / "spot.obj").write_text("\n".join(lines) + "\n")
    (OUT / "spot.mtl").write_text("# Spot's material: its texture map\nnewmtl spot\nKd 1 1 1\nmap_Kd spot_texture.png\n")
    (OUT / "spot_texture.png").write_bytes(texture.read_bytes())


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    shared = Path(__file__).resolve().parents[4] / "shared" / "models" / "classic"
    parser.add_argument("--classic", type=Path, default=shared,
                        help="folder holding teapot.stl, spot.obj and spot_texture.png")
    args = parser.parse_args(argv)
    OUT.mkdir(exist_ok=True)
    pos, nrm, uv, tris = torus_knot()
    write_obj(OUT / "torus_knot.obj", pos, tris, normals=nrm, uvs=uv,
              header="(2,3) torus knot, generated by toonshade.examples.generate (MIT)")
    if (args.classic / "teapot.stl").exists():
        p, f, n, nf = teapot(args.classic / "teapot.stl")
        write_obj(OUT / "teapot.obj", p, f, normals=n, normal_faces=nf,
                  header="The Utah teapot (public domain), Y up, normals with a 40 degree crease angle.\n"
                         "Made by toonshade.examples.generate from trimesh's teapot.stl.")
    if (args.classic / "spot.obj").exists():
        spot(args.classic / "spot.obj", args.classic / "spot_texture.png")
    for file in sorted(OUT.iterdir()):
        print(f"{file.stat().st_size:>9,}  {file}")


if __name__ == "__main__":
    main()
