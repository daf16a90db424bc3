"""Wavefront OBJ (+ MTL) reader.

trimesh's OBJ loader regroups faces by material and re-triangulates quads,
so the file's face order would be lost; this reader keeps it, reports bad
records by line number, and gives per-face material ids for ``usemtl``.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from .build import check_finite, image_to_rgba, triangulate
from .errors import ModelError
from .mesh import Material, Mesh
from .normals import face_normals


def _floats(source: str, lineno: int, key: str, parts: list[str]) -> list[float]:
    try:
        return [float(x) for x in parts]
    except ValueError:
        bad = next(x for x in parts if not _is_float(x))
        raise ModelError(source, f"line {lineno}", f"bad number {bad!r} in {key!r} record") from None


def _is_float(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def read_obj(data: bytes, name: str, path: Path | None) -> Mesh:
    text = data.decode("utf-8", errors="replace")
    positions: list[list[float]] = []
    pos_line: list[int] = []
    colors: list[list[float]] = []
    texcoords: list[list[float]] = []
    normals: list[list[float]] = []
    corner_v: list[int] = []
    corner_t: list[int] = []
    corner_n: list[int] = []
    face_len: list[int] = []
    face_line: list[int] = []
    face_mat: list[int] = []
    mtllibs: list[str] = []
    used: dict[str, int] = {}
    current = -1

    for lineno, raw in enumerate(text.splitlines(), 1):
        parts = raw.split()
        if not parts or parts[0][0] == "#":
            continue
        key = parts[0]
        if key == "v":
            values = _floats(name, lineno, key, parts[1:])
            if len(values) < 3:
                raise ModelError(name, f"line {lineno}", f"'v' record needs 3 coordinates, has {len(values)}")
            positions.append(values[:3])
            pos_line.append(lineno)
            if len(values) >= 6:                      # x y z r g b (common extension)
                colors.append(values[3:6])
        elif key == "vt":
            values = _floats(name, lineno, key, parts[1:])
            if not values:
                raise ModelError(name, f"line {lineno}", "'vt' record without coordinates")
            texcoords.append((values + [0.0])[:2])
        elif key == "vn":
            values = _floats(name, lineno, key, parts[1:])
            if len(values) < 3:
                raise ModelError(name, f"line {lineno}", f"'vn' record needs 3 coordinates, has {len(values)}")
            normals.append(values[:3])
        elif key == "f":
            corners = parts[1:]
            if len(corners) < 3:
                raise ModelError(name, f"line {lineno}", f"face with {len(corners)} corners (needs at least 3)")
            nv, nt, nn = len(positions), len(texcoords), len(normals)
            for token in corners:
                fields = token.split("/")
                try:
                    v = int(fields[0])
                    t = int(fields[1]) if len(fields) > 1 and fields[1] else 0
                    n = int(fields[2]) if len(fields) > 2 and fields[2] else 0
                except ValueError:
                    raise ModelError(name, f"line {lineno}", f"bad face corner {token!r}") from None
                if v == 0:
                    raise ModelError(name, f"line {lineno}", "vertex index 0 (OBJ indices start at 1)")
                # negative indices count back from the records read so far
                corner_v.append(v - 1 if v > 0 else nv + v)
                corner_t.append(t - 1 if t > 0 else (nt + t if t < 0 else -1))
                corner_n.append(n - 1 if n > 0 else (nn + n if n < 0 else -1))
            face_len.append(len(corners))
            face_line.append(lineno)
            face_mat.append(current)
        elif key == "usemtl":
            material = raw.strip()[len("usemtl"):].strip()
            current = used.setdefault(material, len(used))
        elif key == "mtllib":
            mtllibs.append(raw.strip()[len("mtllib"):].strip())
        # o, g, s, l, p, vp, curves...: not needed for a triangle mesh

    if not face_len:
        what = "no faces" if positions else "no vertices or faces"
        raise ModelError(name, None, f"{what} (empty model)")

    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    check_finite(name, pos, "vertex", lambda r: f"line {pos_line[r]}")
    cv = np.asarray(corner_v, dtype=np.int64)
    ct = np.asarray(corner_t, dtype=np.int64)
    cn = np.asarray(corner_n, dtype=np.int64)
    lengths = np.asarray(face_len, dtype=np.int64)
    corner_face = np.repeat(np.arange(len(lengths)), lengths)

    def _check(index: np.ndarray, count: int, what: str, plural: str, optional: bool) -> None:
        bad = (index >= count) | ((index < -1) if optional else (index < 0))
        if bad.any():
            first = int(np.flatnonzero(bad)[0])
            value = int(index[first]) + 1
            raise ModelError(name, f"line {face_line[corner_face[first]]}",
                             f"{what} index {value if value > 0 else value - 1} out of range ({count} {plural})")

    _check(cv, len(pos), "vertex", "vertices", False)
    _check(ct, len(texcoords), "texture coordinate", "texture coordinates", True)
    _check(cn, len(normals), "normal", "normals", True)

    tri, tri_face = triangulate(lengths)
    tv, tt, tn = cv[tri], ct[tri], cn[tri]                     # (T, 3) each

    # corners without a normal get their triangle's flat normal
    file_normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    check_finite(name, file_normals, "normal", lambda r: f"'vn' record {r + 1}")
    flat = face_normals(pos, tv)
    missing = tn < 0
    tn = np.where(missing, len(file_normals) + np.arange(len(tv))[:, None], tn)
    all_normals = np.concatenate([file_normals, flat.astype(np.float64)])

    # split vertices wherever corners differ, keeping first-appearance order
    keys = np.stack([tv.reshape(-1), tt.reshape(-1), tn.reshape(-1)], axis=1)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    indices = rank[inverse.reshape(-1)].reshape(-1, 3)
    unique_keys = keys[first[order]]

    uv_layers = []
    if (ct >= 0).any():
        uv = np.asarray(texcoords, dtype=np.float64).reshape(-1, 2)
        check_finite(name, uv, "texture", lambda r: f"'vt' record {r + 1}")
        uv = np.concatenate([uv, np.zeros((1, 2))])             # index -1: corners without a 'vt'
        uv_layers.append(uv[unique_keys[:, 1]])
    vertex_colors = None
    if colors and len(colors) == len(positions):
        c = np.asarray(colors, dtype=np.float64)
        vertex_colors = np.clip(c / 255.0 if c.max() > 1.0 else c, 0.0, 1.0)[unique_keys[:, 0]]

    materials, material_ids = [], None
    if used:
        library = _read_mtllibs(name, path, mtllibs)
        materials = [library.get(m) or Material(name=m) for m in used]
        fm = np.asarray(face_mat, dtype=np.int64)
        if (fm < 0).any():                                     # faces before the first usemtl
            materials.insert(0, Material(name=""))
            fm = fm + 1
        material_ids = fm[tri_face]

    elif uv_layers and path is not None:
        materials = _sidecar_texture(name, path)

    return Mesh(positions=pos[unique_keys[:, 0]], indices=indices,
                normals=all_normals[unique_keys[:, 2]], uv_layers=uv_layers,
                colors=vertex_colors, material_ids=material_ids, materials=materials,
                source_format="obj")


def _sidecar_texture(name: str, path: Path) -> list[Material]:
    """An OBJ with UVs but no materials often ships its texture beside it
    (``spot.obj`` + ``spot_texture.png``): use such a file as the texture of
    one default material."""
    for suffix in ("_texture", "_diffuse", "_albedo", ""):
        for ext in (".png", ".jpg", ".jpeg"):
            file = path.with_name(path.stem + suffix + ext)
            if file.is_file():
                texture = _read_texture(name, 0, file.parent, file.name)
                return [Material(name=path.stem, texture=texture, extras={"texture_beside_model": file.name})]
    return []


# -- MTL ----------------------------------------------------------------------

def _read_mtllibs(name: str, path: Path | None, mtllibs: list[str]) -> dict[str, Material]:
    library: dict[str, Material] = {}
    for lib in mtllibs:
        if path is None:
            warnings.warn(f"{name}: material library {lib!r} not read (model given as bytes, no folder to look in)")
            continue
        candidates = [path.parent / lib] + [path.parent / part for part in lib.split()]
        file = next((c for c in candidates if c.is_file()), None)
        if file is None:
            warnings.warn(f"{name}: material library {lib!r} not found next to the model")
            continue
        library.update(read_mtl(file.read_bytes(), file.name, file.parent))
    return library


def read_mtl(data: bytes, name: str, folder: Path | None) -> dict[str, Material]:
    """Materials of an MTL file: ``Kd`` is the colour, ``map_Kd`` the texture;
    every other statement is kept in ``extras``."""
    materials: dict[str, Material] = {}
    material: Material | None = None
    for lineno, raw in enumerate(data.decode("utf-8", errors="replace").splitlines(), 1):
        parts = raw.split()
        if not parts or parts[0].startswith("#"):
            continue
        key = parts[0]
        if key == "newmtl":
            material = Material(name=raw.strip()[len("newmtl"):].strip())
            materials[material.name] = material
            continue
        if material is None:
            raise ModelError(name, f"line {lineno}", f"{key!r} before any 'newmtl'")
        if key == "Kd":
            values = _floats(name, lineno, key, parts[1:4])
            if len(values) != 3:
                raise ModelError(name, f"line {lineno}", "'Kd' needs 3 values")
            material.color = tuple(float(np.clip(v, 0.0, 1.0)) for v in values)
        elif key == "map_Kd":
            file = parts[-1]                                    # options (-s, -o ...) come first
            material.extras["map_Kd"] = file
            material.texture = _read_texture(name, lineno, folder, file)
        else:
            values = [float(x) for x in parts[1:] if _is_float(x)]
            material.extras[key] = (values[0] if len(values) == 1 else values) if values and \
                len(values) == len(parts) - 1 else " ".join(parts[1:])
    return materials


def _read_texture(name: str, lineno: int, folder: Path | None, file: str) -> np.ndarray | None:
    if folder is None:
        return None
    target = folder / file.replace("\\", "/")
    if not target.is_file():
        warnings.warn(f"{name}: line {lineno}: texture {file!r} not found")
        return None
    from PIL import Image, UnidentifiedImageError
    try:
        with Image.open(target) as image:
            return image_to_rgba(image)
    except (UnidentifiedImageError, OSError) as exc:
        raise ModelError(name, f"line {lineno}", f"texture {file!r} cannot be read: {exc}") from None
