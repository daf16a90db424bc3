"""Wavefront OBJ (+ MTL) reader.

trimesh's OBJ loader regroups faces by material and re-triangulates quads,
so the file's face order would be lost; this reader keeps it, reports bad
records by line number, and gives per-face material ids for ``usemtl``.
"""
from __future__ import annotations

import io
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import sidefiles
from .build import check_finite, image_to_rgba, triangulate
from .corners import combine_keys, first_appearance
from .errors import ModelError, is_strict, recoverable
from .jsonparse import short
from .limits import MAX_NUMBER_CHARS, check_number_tokens, check_triangles
from .mesh import Material, Mesh
from .normals import face_normals


def _floats(source: str, lineno: int, key: str, parts: list[str]) -> list[float]:
    try:
        return [float(x) for x in parts]
    except ValueError:
        bad = next(x for x in parts if not _is_float(x))
        raise ModelError(source, f"line {lineno}", f"bad number {short(bad)} in {key!r} record") from None


def _is_float(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


_CORNER_PATTERNS = [   # (regex for every corner, fields per corner, which of v/t/n they are)
    (re.compile(r"-?\d+(?:\n-?\d+)*"), 1, (0,)),
    (re.compile(r"-?\d+//-?\d+(?:\n-?\d+//-?\d+)*"), 2, (0, 2)),
    (re.compile(r"-?\d+/-?\d+/-?\d+(?:\n-?\d+/-?\d+/-?\d+)*"), 3, (0, 1, 2)),
    (re.compile(r"-?\d+/-?\d+(?:\n-?\d+/-?\d+)*"), 2, (0, 1)),
]


_NUMBER_RECORDS = ("v", "vt", "vn", "f")


def _vectors(name: str, key: str, records: list[list[str]], lines: list[int], need: int) -> np.ndarray:
    """The numbers of 'v'/'vt'/'vn' records as an (N, k) float array, k the
    smallest count any record has (>= need)."""
    if not records:
        return np.zeros((0, need))
    width = min(len(r) for r in records) - 1
    if width < need:
        row = next(i for i, r in enumerate(records) if len(r) - 1 < need)
        raise ModelError(name, f"line {lines[row]}",
                         f"{key!r} record needs {need} numbers, has {len(records[row]) - 1}")
    try:
        return np.array([r[1:width + 1] for r in records], dtype=np.float64)
    except ValueError:
        for row, r in enumerate(records):
            _floats(name, lines[row], key, r[1:width + 1])
        raise


def _corners(name: str, tokens: list[str], face_len: list[int], face_line: list[int]) -> np.ndarray:
    """(C, 3) int64 v/t/n numbers of the face corners as written (0: absent)."""
    text = "\n".join(tokens)
    for pattern, width, columns in _CORNER_PATTERNS:
        if pattern.fullmatch(text):
            try:
                numbers = np.array(text.replace("/", " ").split(), dtype=np.int64).reshape(-1, width)
            except (OverflowError, ValueError):              # an index beyond int64: found below
                break
            out = np.zeros((len(tokens), 3), dtype=np.int64)
            out[:, columns] = numbers
            return out
    out = np.zeros((len(tokens), 3), dtype=np.int64)      # mixed corner styles: one by one
    line_of = np.repeat(np.asarray(face_line), face_len)
    for i, token in enumerate(tokens):
        fields = token.split("/")
        try:
            if len(fields) > 3 or not fields[0]:
                raise ValueError
            values = [int(f) if f else 0 for f in fields] + [0] * (3 - len(fields))
        except ValueError:
            raise ModelError(name, f"line {line_of[i]}", f"bad face corner {short(token)}") from None
        if any(abs(v) >= 2 ** 62 for v in values):
            raise ModelError(name, f"line {line_of[i]}", f"index {short(token)} is too large")
        out[i] = values
    return out


@dataclass
class _Scan:
    """The records of an OBJ file that a triangle mesh needs, by kind."""

    records: dict            # 'v' / 'vt' / 'vn' -> the records' tokens (the key first)
    record_lines: dict       # the same -> their 1-based line numbers
    tokens: list             # every face corner as written, face after face
    face_len: list           # corners of each face
    face_line: list          # line of each face
    face_mat: np.ndarray     # the usemtl in force at each face (-1: none yet)
    face_seen: np.ndarray    # (F, 3): v, vt, vn records read before each face
    mtllibs: list
    used: dict               # usemtl names -> material number, in order of first use


def _scan(text: str, name: str) -> _Scan:
    """Sort the lines by their first token. A line is split as a loop over
    lines would split it (``splitlines``, then ``split``), and the errors are
    those of such a loop, the first in the file; the bookkeeping (which
    records come before each face, which material is in force) is done in
    bulk, not per line. Comments, o, g, s, l, p, vp, curves...
    are not needed for a triangle mesh."""
    lines = text.splitlines()
    split = [line.split() for line in lines]
    keys = [p[0] if p else "" for p in split]
    key_of = np.array(keys) if keys else np.zeros(0, "U1")
    rows = {k: np.flatnonzero(key_of == k).tolist() for k in ("v", "vt", "vn", "f", "usemtl", "mtllib")}
    faces = rows["f"]
    short = [i for i in faces if len(split[i]) < 4]       # recoverable: dropped, or the first error if strict
    first = short[0] if short and is_strict() else None
    long_line = MAX_NUMBER_CHARS + 4          # shorter lines cannot hold a too long number
    lengths = np.fromiter(map(len, lines), dtype=np.int64, count=len(lines))
    for i in np.flatnonzero(lengths > long_line).tolist():
        if first is not None and i > first:
            break
        if keys[i] in _NUMBER_RECORDS:
            check_number_tokens(split[i][1:], name, lambda _, n=i + 1: f"line {n}", 3 if keys[i] == "f" else 1)
    if short:
        recoverable(name, f"line {short[0] + 1}", f"face with {len(split[short[0]]) - 1} corners (needs at least 3)",
                    len(short), "faces with fewer than 3 corners")
        dropped = set(short)
        faces = [i for i in faces if i not in dropped]
    used: dict[str, int] = {}
    materials = [used.setdefault(lines[i].strip()[len("usemtl"):].strip(), len(used)) for i in rows["usemtl"]]
    at = np.asarray(faces, dtype=np.int64)
    in_force = np.searchsorted(np.asarray(rows["usemtl"], dtype=np.int64), at) - 1
    face_mat = np.asarray(materials + [-1], dtype=np.int64)[in_force]              # -1: before any usemtl
    seen = np.stack([np.searchsorted(np.asarray(rows[k], dtype=np.int64), at) for k in ("v", "vt", "vn")], axis=1)
    return _Scan(records={k: [split[i] for i in rows[k]] for k in ("v", "vt", "vn")},
                 record_lines={k: [i + 1 for i in rows[k]] for k in ("v", "vt", "vn")},
                 tokens=[t for i in faces for t in split[i][1:]], face_len=[len(split[i]) - 1 for i in faces],
                 face_line=[i + 1 for i in faces], face_mat=face_mat, face_seen=seen.reshape(-1, 3),
                 mtllibs=[lines[i].strip()[len("mtllib"):].strip() for i in rows["mtllib"]], used=used)


def read_obj(data: bytes, name: str, path: Path | None) -> Mesh:
    text = data.decode("utf-8", errors="replace")
    scan = _scan(text, name)
    records, record_lines, tokens = scan.records, scan.record_lines, scan.tokens
    face_len, face_line, face_mat, mtllibs, used = scan.face_len, scan.face_line, scan.face_mat, scan.mtllibs, scan.used
    v_rec, vt_rec, vn_rec = records["v"], records["vt"], records["vn"]

    vertex = _vectors(name, "v", v_rec, record_lines["v"], 3)
    pos_line = record_lines["v"]
    pos = vertex[:, :3]
    check_finite(name, pos, "vertex", lambda r: f"line {pos_line[r]}")
    colors = vertex[:, 3:6] if vertex.shape[1] >= 6 else None    # x y z r g b (a common extension)
    texcoords = _vectors(name, "vt", vt_rec, record_lines["vt"], 1)
    texcoords = np.concatenate([texcoords, np.zeros((len(texcoords), 1))], axis=1)[:, :2]
    normals = _vectors(name, "vn", vn_rec, record_lines["vn"], 3)[:, :3]
    if not face_len:
        what = "no faces" if v_rec else "no vertices or faces"
        raise ModelError(name, None, f"{what} (empty model)")

    lengths = np.asarray(face_len, dtype=np.int64)
    check_triangles(int(lengths.sum()) - 2 * len(lengths), name, None, f"{len(lengths):,} faces")
    corner_face = np.repeat(np.arange(len(lengths)), lengths)
    written = _corners(name, tokens, face_len, face_line)
    zero_v = np.flatnonzero(written[:, 0] == 0)
    if len(zero_v):
        raise ModelError(name, f"line {face_line[corner_face[zero_v[0]]]}",
                         "vertex index 0 (OBJ indices start at 1)")
    seen = scan.face_seen[corner_face]
    # positive: 1-based; negative: counting back from the records read so far; 0: absent (t, n)
    resolved = np.where(written > 0, written - 1, np.where(written < 0, seen + written, -1))
    before_start = np.argwhere((written < 0) & (resolved < 0))
    if len(before_start):
        row, col = before_start[0]
        what = ("vertex", "texture coordinate", "normal")[col]
        raise ModelError(name, f"line {face_line[corner_face[row]]}",
                         f"{what} index {int(written[row, col])} points before the first {what}")
    cv, ct, cn = resolved[:, 0], resolved[:, 1], resolved[:, 2]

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
    file_normals = normals
    check_finite(name, file_normals, "normal", lambda r: f"'vn' record {r + 1}")
    flat = face_normals(pos, tv)
    missing = tn < 0
    tn = np.where(missing, len(file_normals) + np.arange(len(tv))[:, None], tn)
    all_normals = np.concatenate([file_normals, flat.astype(np.float64)])

    # split vertices wherever corners differ, keeping first-appearance order
    keys = np.stack([tv.reshape(-1), tt.reshape(-1), tn.reshape(-1)], axis=1)
    # one int64 per corner in the rows' order (a tenth of np.unique(axis=0)'s time)
    packed, _ = combine_keys([(keys[:, 0], len(pos)), (keys[:, 1] + 1, len(texcoords) + 1),
                              (keys[:, 2] + 1, len(all_normals) + 1)])
    vertex, src = first_appearance(packed)
    indices = vertex.reshape(-1, 3)
    unique_keys = keys[src]

    uv_layers = []
    if (ct >= 0).any():
        uv = texcoords
        check_finite(name, uv, "texture", lambda r: f"'vt' record {r + 1}")
        uv = np.concatenate([uv, np.zeros((1, 2))])             # index -1: corners without a 'vt'
        uv_layers.append(uv[unique_keys[:, 1]])
    vertex_colors = None
    if colors is not None:
        check_finite(name, colors, "colour", lambda r: f"line {pos_line[r]}")
        c = np.clip(colors / 255.0 if colors.max() > 1.0 else colors, 0.0, 1.0)
        vertex_colors = c[unique_keys[:, 0]]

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
                source_format="obj", normals_from_file=bool(len(missing)) and not missing.all())


def _sidecar_texture(name: str, path: Path) -> list[Material]:
    """An OBJ with UVs but no materials often ships its texture beside it
    (``spot.obj`` + ``spot_texture.png``): use such a file as the texture of
    one default material."""
    if sidefiles.active() is not None:                         # load(side_files=...): never the disk
        for suffix in ("_texture", "_diffuse", "_albedo", ""):
            for ext in (".png", ".jpg", ".jpeg"):
                if sidefiles.lookup(path.stem + suffix + ext) is not None:
                    texture = _read_texture(name, 0, None, path.stem + suffix + ext)
                    return [Material(name=path.stem, texture=texture,
                                     extras={"texture_beside_model": path.stem + suffix + ext})]
        return []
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
        if sidefiles.active() is not None:                     # load(side_files=...): never the disk
            found = next(((c, d) for c in [lib] + lib.split() if (d := sidefiles.lookup(c)) is not None), None)
            if found is None:
                warnings.warn(f"{name}: material library {lib!r} not found next to the model")
            else:
                library.update(read_mtl(found[1], Path(found[0]).name, None))
            continue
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
            if not all(math.isfinite(v) for v in values):
                raise ModelError(name, f"line {lineno}", "'Kd' needs finite numbers")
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
    if sidefiles.active() is not None:                         # load(side_files=...): never the disk
        data = sidefiles.lookup(file)
        if data is None:
            warnings.warn(f"{name}: line {lineno}: texture {file!r} not found")
            return None
        folder, file = None, io.BytesIO(data)
    elif folder is None:
        return None
    target = file if folder is None else folder / file.replace("\\", "/")
    if folder is not None and not target.is_file():
        warnings.warn(f"{name}: line {lineno}: texture {file!r} not found")
        return None
    from PIL import Image, UnidentifiedImageError
    try:
        with Image.open(target) as image:
            return image_to_rgba(image)
    except (UnidentifiedImageError, OSError, ValueError, Image.DecompressionBombError) as exc:
        raise ModelError(name, f"line {lineno}", f"texture {file!r} cannot be read: {exc}") from None
