"""A hostile corpus: deterministic mutations of small models in every format
the loaders read, each run through `toonshade info` (or render, batch,
animate: ``--command``) under a 3 GB address-space limit and a timeout.

    .venv/bin/python tests/hostile_corpus.py [--dir DIR] [--jobs 2] [--json] [--command C] [--bases A,B]

Every case must end with exit 0, or exit 2 and exactly one line on stderr:
no traceback, no hang, no crash, no internal error (exit 70). Prints the
figures (cases, exit 0, exit 2, failures) and, with ``--json``, one JSON
object on its last line. Exit status 0 when there is no failure.

Bases (written here, no fixture needed): three.js JSON format 3 (with
materials), BufferGeometry, Object JSON; OBJ + MTL + a PNG texture; PLY
ASCII, binary little and big endian; OFF; STL ASCII and binary; glTF
(embedded buffer), GLB (embedded PNG texture) and a skinned GLB with a clip; 3MF. Mutations: bit
flips, truncations, byte runs inserted, deleted or overwritten, number
tokens replaced by huge or odd ones (20 MB of digits, 20-digit integers,
1e400, 3.9e24, nan...), declared counts made huge, PLY list count types
changed, JSON nested thousands deep, Object/glTF instancing amplified,
indices out of range, embedded textures corrupted, 3MF XML mutated inside
its ZIP; 3MF components placing a triangle 10^12 times, a member inflating
to 64 MB, a billion-laughs DOCTYPE; glTF nodes placing 10^6 nodes.

Every case also records its wall time and peak RSS (the child's
``ru_maxrss``): over PEAK_MB or TIMEOUT_S is a failure too.

Each case runs in a child forked from one process that has imported the
CLI (an import costs ~0.5 s, a fork ~1 ms): the child sets RLIMIT_AS and an
alarm, points fds 1 and 2 at files and calls the CLI's own ``main(["info",
FILE])`` — exactly what the `toonshade` script runs. A SIGALRM death is a
hang, any other signal a crash.
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")     # forked children must not inherit BLAS threads

import argparse
import io
import json
import random
import re
import resource
import shutil
import signal
import struct
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

ADDRESS_SPACE = 3 * 2 ** 30
TIMEOUT_S = 30
#: the most resident memory one case may take (issue 23's goal: under 1.5 GB)
PEAK_MB = 1500
HUGE_DIGITS = 20_000_000

# -- base models --------------------------------------------------------------------


def _grid(n: int = 4):
    """A small bumpy grid: positions (N, 3), quads (Q, 4), normals (N, 3), uvs (N, 2)."""
    xs, zs = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    ys = 0.2 * np.sin(3 * xs) * np.cos(2 * zs)
    pos = np.stack([xs.ravel(), ys.ravel(), zs.ravel()], axis=1).round(4)
    quads = [[r * n + c, r * n + c + 1, (r + 1) * n + c + 1, (r + 1) * n + c]
             for r in range(n - 1) for c in range(n - 1)]
    normals = np.tile([0.0, 1.0, 0.0], (len(pos), 1))
    uvs = np.stack([(xs.ravel() + 1) / 2, (zs.ravel() + 1) / 2], axis=1).round(4)
    return pos, np.array(quads, dtype=int), normals, uvs


def _png(size: int = 4) -> bytes:
    from PIL import Image
    buf = io.BytesIO()
    Image.fromarray(np.arange(size * size * 3, dtype=np.uint8).reshape(size, size, 3)).save(buf, "PNG")
    return buf.getvalue()


def _num(v) -> str:
    return f"{float(v):.4g}"


def base_files() -> dict[str, dict[str, bytes]]:
    """name -> {file name: bytes}; the first file is the model, others its side files."""
    pos, quads, normals, uvs = _grid()
    tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    out: dict[str, dict[str, bytes]] = {}

    # three.js format 3: quads with material, vertex uvs and vertex normals (type 1+2+8+32 = 43)
    faces = []
    for k, q in enumerate(quads.tolist()):
        faces += [43, *q, k % 2, *q, *q]
    out["threejs3"] = {"m.json": json.dumps({
        "metadata": {"formatVersion": 3}, "scale": 1.0, "vertices": pos.ravel().tolist(),
        "normals": normals.ravel().tolist(), "uvs": [uvs.ravel().tolist()], "colors": [16711680],
        "faces": faces, "materials": [{"DbgName": "a", "colorDiffuse": [1, 0, 0]},
                                      {"DbgName": "b", "DbgColor": 255}]}).encode()}
    geometry = {"uuid": "g", "type": "BufferGeometry", "data": {
        "attributes": {"position": {"itemSize": 3, "type": "Float32Array", "array": pos.ravel().tolist()},
                       "normal": {"itemSize": 3, "type": "Float32Array", "array": normals.ravel().tolist()},
                       "uv": {"itemSize": 2, "type": "Float32Array", "array": uvs.ravel().tolist()}},
        "index": {"type": "Uint16Array", "array": tris.ravel().tolist()},
        "groups": [{"start": 0, "count": 3 * len(tris), "materialIndex": 0}]}}
    out["threejs4-buffer"] = {"b.json": json.dumps({"metadata": {"version": 4.4, "type": "BufferGeometry"},
                                                    **geometry}).encode()}
    out["threejs4-object"] = {"o.json": json.dumps({
        "metadata": {"version": 4.4, "type": "Object"}, "geometries": [geometry],
        "materials": [{"uuid": "m", "type": "MeshLambertMaterial", "color": 16777215}],
        "object": {"uuid": "s", "type": "Scene", "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
                   "children": [{"uuid": f"n{i}", "type": "Mesh", "geometry": "g", "material": "m",
                                 "position": [i, 0, 0], "rotation": [0, 0.1 * i, 0], "scale": [1, 1, 1]}
                                for i in range(3)]}}).encode()}

    obj = ["mtllib m.mtl", "o grid"] + [f"v {' '.join(map(_num, p))}" for p in pos] + \
        [f"vt {' '.join(map(_num, t))}" for t in uvs] + [f"vn {' '.join(map(_num, n))}" for n in normals]
    for k, q in enumerate(quads):
        if k % 3 == 0:
            obj.append(f"usemtl {'ab'[k % 2]}")
        obj.append("f " + " ".join(f"{i + 1}/{i + 1}/{i + 1}" for i in q) if k % 2 else
                   "f " + " ".join(f"{i - len(pos)}//{i - len(pos)}" for i in q[:3]))
    mtl = "newmtl a\nKd 1 0 0\nmap_Kd t.png\nnewmtl b\nKd 0 0.5 1\nNs 10\n"
    out["obj"] = {"m.obj": "\n".join(obj).encode() + b"\n", "m.mtl": mtl.encode(), "t.png": _png()}

    colors = (np.abs(pos) * 200).astype(int) % 256
    header = ("ply\nformat {fmt} 1.0\ncomment hostile\nelement vertex %d\nproperty float x\nproperty float y\n"
              "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n"
              "property uchar green\nproperty uchar blue\nelement face %d\n"
              "property list uchar int vertex_indices\nend_header\n") % (len(pos), len(quads) + 2)
    polys = [list(q) for q in quads] + [list(tris[0]), list(tris[1])]
    body = "".join(f"{' '.join(map(_num, p))} {' '.join(map(_num, n))} {' '.join(map(str, c))}\n"
                   for p, n, c in zip(pos, normals, colors))
    body += "".join(f"{len(f)} {' '.join(map(str, f))}\n" for f in polys)
    out["ply-ascii"] = {"a.ply": header.format(fmt="ascii").encode() + body.encode()}
    for endian, fmt in (("<", "binary_little_endian"), (">", "binary_big_endian")):
        raw = b"".join(struct.pack(endian + "6f3B", *p, *n, *c) for p, n, c in zip(pos, normals, colors))
        raw += b"".join(struct.pack(endian + "B%di" % len(f), len(f), *f) for f in polys)
        out[f"ply-{fmt}"] = {f"{fmt[7:]}.ply": header.format(fmt=fmt).encode() + raw}

    off = ["COFF", f"{len(pos)} {len(quads)} 0"] + \
        [f"{' '.join(map(_num, p))} {' '.join(map(str, c))} 255" for p, c in zip(pos, colors)] + \
        [f"4 {' '.join(map(str, q))}" for q in quads]
    out["off"] = {"m.off": ("\n".join(off) + "\n").encode()}

    tri_pos = pos[tris]
    stl = ["solid grid"]
    for t in tri_pos:
        stl += ["  facet normal 0 1 0", "    outer loop"] + [f"      vertex {' '.join(map(_num, v))}" for v in t] + \
            ["    endloop", "  endfacet"]
    stl.append("endsolid grid")
    out["stl-ascii"] = {"a.stl": ("\n".join(stl) + "\n").encode()}
    out["stl-binary"] = {"b.stl": b"binary grid".ljust(80, b" ") + struct.pack("<I", len(tri_pos)) + b"".join(
        struct.pack("<12fH", 0, 1, 0, *t.ravel(), 0) for t in tri_pos.astype(np.float32))}

    import trimesh
    from PIL import Image
    mesh = trimesh.Trimesh(pos, tris, process=False)
    mesh.visual = trimesh.visual.TextureVisuals(uv=uvs, image=Image.open(io.BytesIO(_png())))
    scene = trimesh.Scene()
    for i in range(2):
        scene.add_geometry(mesh, node_name=f"n{i}", geom_name="grid", transform=trimesh.transformations.translation_matrix([i, 0, 0]))
    out["glb"] = {"m.glb": scene.export(file_type="glb")}
    files = trimesh.Scene(trimesh.Trimesh(pos, tris, process=False)).export(file_type="gltf", embed_buffers=True)
    name = next(k for k in files if k.endswith(".gltf"))
    out["gltf"] = {"m.gltf": files[name] if isinstance(files[name], bytes) else files[name].encode()}
    out["3mf"] = {"m.3mf": trimesh.Trimesh(pos, tris, process=False).export(file_type="3mf")}
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from gltf_files import bent_cylinder
    out["glb-skinned"] = {"m.glb": bent_cylinder(rings=5, segments=6)}   # a skin and a clip (toonshade animate)
    return out


# -- mutations -----------------------------------------------------------------------

NUMBERS = ["1" * 25, "9" * 20, "-" + "9" * 20, "1e400", "-1e400", "3.9e24", "-3.9e24", "nan", "NaN", "inf",
           "-inf", "4294967296", "-2147483649", "65536", "-1", "0", "1e-400", "0x10", "1" * 5000, "1." + "1" * 5000,
           "3.4028236e38", "18446744073709551616", "1e38", "++1", "."]
NUMBER_RE = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _bytes_mutation(data: bytes, rng: random.Random) -> tuple[str, bytes]:
    b = bytearray(data)
    kind = rng.choice(["flip", "flip", "truncate", "insert", "delete", "overwrite", "duplicate", "zero"])
    if kind == "flip":
        for _ in range(rng.randint(1, 16)):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
    elif kind == "truncate":
        del b[rng.randrange(len(b)):]
    elif kind == "insert":
        i = rng.randrange(len(b) + 1)
        b[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
    elif kind == "delete":
        i = rng.randrange(len(b))
        del b[i:i + rng.randint(1, 256)]
    elif kind == "overwrite":
        i = rng.randrange(len(b))
        b[i:i + 8] = rng.choice([b"\xff" * 8, b"\x7f\xff\xff\xff\xff\xff\xff\xff", b"\x00" * 8, b"\x80" * 8])
    elif kind == "duplicate":
        i = rng.randrange(len(b))
        j = min(len(b), i + rng.randint(1, 512))
        b[j:j] = b[i:j] * rng.randint(1, 50)
    else:
        i = rng.randrange(len(b))
        b[i:i + rng.randint(1, 64)] = b"\x00" * 16
    return kind, bytes(b)


def _number_mutation(data: bytes, rng: random.Random) -> tuple[str, bytes]:
    matches = list(NUMBER_RE.finditer(data))
    if not matches:
        return _bytes_mutation(data, rng)
    out = data
    for _ in range(rng.randint(1, 3)):
        m = rng.choice(list(NUMBER_RE.finditer(out)))
        out = out[:m.start()] + rng.choice(NUMBERS).encode() + out[m.end():]
    return "number", out


def _json_mutation(doc, rng: random.Random) -> tuple[str, object]:
    """Replace one value anywhere in a JSON document by something hostile."""
    doc = json.loads(json.dumps(doc))
    paths = []

    def walk(node, path):
        paths.append(path)
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, path + (k,))
        elif isinstance(node, list) and len(node) < 64:
            for i, v in enumerate(node):
                walk(v, path + (i,))
        elif isinstance(node, list):
            for i in rng.sample(range(len(node)), 8):
                walk(node[i], path + (i,))

    walk(doc, ())
    path = rng.choice(paths[1:])
    kind = rng.choice(["deep", "number", "type", "big-list", "delete", "string"])
    if kind == "deep":
        depth = rng.choice([200, 400, 900, 1100])
        value = "__DEEP%d__" % depth
    elif kind == "number":
        value = "__NUM%d__" % rng.randrange(len(NUMBERS))
    elif kind == "type":
        value = rng.choice([None, True, "x", {}, [], {"a": 1}, [1, "2"], -1, 1.5, 2 ** 64])
    elif kind == "big-list":
        value = [rng.randint(-5, 70) for _ in range(rng.randint(1, 300))]
    elif kind == "string":
        value = rng.choice(["", "../../etc/passwd", "\u0000", "x" * 5000, "data:image/png;base64,AAAA"])
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    if kind == "delete":
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return f"json-{kind}", doc


def _dump_json(doc) -> bytes:
    text = json.dumps(doc)

    def deep(m):
        n = int(m.group(1))
        return "[" * n + "1" + "]" * n
    text = re.sub(r'"__DEEP(\d+)__"', deep, text)
    text = re.sub(r'"__NUM(\d+)__"', lambda m: NUMBERS[int(m.group(1))], text)
    return text.encode()


def _special_cases(files: dict[str, dict[str, bytes]]) -> list[tuple[str, str, dict[str, bytes]]]:
    """Hand-made hostile files: amplification, huge counts, huge numbers, deep nesting."""
    cases = []
    big = "1" * HUGE_DIGITS

    def add(base, label, name, data, side=None):
        model = next(iter(files[base]))
        entry = {name or model: data}
        if side:
            entry.update(side)
        cases.append((base, label, entry))

    obj = files["obj"]["m.obj"]
    add("obj", "20MB-number-v", None, obj.replace(b"v ", b"v " + big.encode() + b" ", 1))
    add("obj", "20MB-number-f", None, obj + b"f 1 2 " + big.encode() + b"\n")
    add("obj", "20-digit-index", None, obj + b"f 1 2 99999999999999999999\n")
    add("obj", "mtllib-abs", None, b"mtllib /etc/passwd\nusemtl x\n" + obj)
    add("obj", "many-faces", None, obj + b"f 1 2 3\n" * 200_000)
    for base in ("threejs3", "threejs4-buffer", "threejs4-object", "gltf"):
        model = next(iter(files[base]))
        text = files[base][model]
        m = NUMBER_RE.search(text, text.find(b"[", 20))
        add(base, "20MB-number", None, text[:m.start()] + big.encode() + text[m.end():])
        add(base, "20MB-float", None, text[:m.start()] + b"1." + big.encode() + text[m.end():])
        for depth in (300, 1100, 100_000):
            add(base, f"deep-{depth}", None, text[:m.start()] + b"[" * depth + b"1" + b"]" * depth + text[m.end():])
        add(base, "deep-unclosed", None, text[:m.start()] + b"[" * 100_000)
        add(base, "deep-object", None, text[:m.start()] + b'{"a":' * 5000 + b"1" + b"}" * 5000 + text[m.end():])
    # Object JSON: children sharing one geometry, 0.2 MB describing millions of triangles
    doc = json.loads(files["threejs4-object"]["o.json"])
    g = doc["geometries"][0]["data"]
    g["index"]["array"] = g["index"]["array"] * 150
    g["index"]["type"] = "Uint32Array"
    g["groups"] = []
    doc["object"]["children"] = [{"type": "Mesh", "geometry": "g"} for _ in range(8000)]    # 21.6M triangles
    add("threejs4-object", "amplified", None, json.dumps(doc).encode())
    nested = {"type": "Mesh", "geometry": "g"}
    for _ in range(400):
        nested = {"type": "Group", "children": [nested, {"type": "Mesh", "geometry": "g"}]}
    doc["object"] = nested
    add("threejs4-object", "nested-groups", None, json.dumps(doc).encode())
    # three.js format 3 with huge declared things
    doc3 = json.loads(files["threejs3"]["m.json"])
    doc3["faces"] = [255] + [0] * 20
    add("threejs3", "all-bits", None, json.dumps(doc3).encode())
    # PLY: counts and list types
    for base in ("ply-ascii", "ply-binary_little_endian", "ply-binary_big_endian"):
        model = next(iter(files[base]))
        ply = files[base][model]
        for count in (b"4294967295", b"99999999999999999999", b"-1", b"0"):
            add(base, f"face-count-{count.decode()}", None, re.sub(rb"element face \d+", b"element face " + count, ply))
            add(base, f"vertex-count-{count.decode()}", None, re.sub(rb"element vertex \d+", b"element vertex " + count, ply))
        for ctype in (b"uint", b"int", b"float", b"double", b"char", b"ushort", b"uint8"):
            add(base, f"list-{ctype.decode()}", None, ply.replace(b"list uchar int", b"list " + ctype + b" int"))
        add(base, "list-int-float", None, ply.replace(b"list uchar int", b"list uchar float"))
    ply = files["ply-ascii"]["a.ply"]
    add("ply-ascii", "20MB-number", None, ply.replace(b"end_header\n", b"end_header\n" + big.encode() + b" ", 1))
    add("ply-ascii", "huge-list", None, ply.replace(b"\n4 ", b"\n4000000000 ", 1))
    add("ply-ascii", "inf-list", None, ply.replace(b"\n4 ", b"\n1e400 ", 1))
    # OFF / STL counts and numbers
    off = files["off"]["m.off"]
    add("off", "huge-counts", None, off.replace(b"16 9 0", b"99999999999 99999999999 0"))
    add("off", "20MB-number", None, off.replace(b"\n-1 ", b"\n" + big.encode() + b" ", 1))
    add("off", "huge-face", None, off.replace(b"\n4 ", b"\n99999999999999999999 ", 1))
    stl = files["stl-binary"]["b.stl"]
    add("stl-binary", "count-max", None, stl[:80] + struct.pack("<I", 2 ** 32 - 1) + stl[84:])
    add("stl-binary", "huge-coordinates", None, stl[:80] + struct.pack("<I", 1) + struct.pack(
        "<12fH", 0, 1, 0, 3.9e24, 0, 0, 0, 3.9e24, 0, 0, 0, 3.9e24, 0))
    sa = files["stl-ascii"]["a.stl"]
    add("stl-ascii", "20MB-number", None, sa.replace(b"vertex ", b"vertex " + big.encode() + b" ", 1))
    add("stl-ascii", "huge-coordinates", None, NUMBER_RE.sub(b"3.9e24", sa))
    # glTF/GLB: accessor counts, node cycles and instancing, broken textures
    gltf = json.loads(files["gltf"]["m.gltf"])
    for key, value in (("count", 2 ** 31), ("count", 10 ** 12), ("byteOffset", 2 ** 40), ("componentType", 5130)):
        doc = json.loads(json.dumps(gltf))
        doc["accessors"][0][key] = value
        add("gltf", f"accessor-{key}-{value}", None, json.dumps(doc).encode())
    doc = json.loads(json.dumps(gltf))
    doc["nodes"] = [{"mesh": 0, "children": [1]}, {"mesh": 0, "children": [0]}]
    doc["scenes"] = [{"nodes": [0]}]
    add("gltf", "node-cycle", None, json.dumps(doc).encode())
    doc["nodes"] = [{"mesh": 0, "children": list(range(1, 31))}] + [{"mesh": 0, "children": list(range(k + 1, 31))}
                                                                      for k in range(1, 31)]
    add("gltf", "node-dag", None, json.dumps(doc).encode())
    doc["nodes"] = [{"mesh": 0}] * 10_000
    doc["scenes"] = [{"nodes": list(range(10_000))}]
    add("gltf", "many-nodes", None, json.dumps(doc).encode())
    doc["nodes"] = [{"mesh": 0}] + [{"children": [k] * 10} for k in range(6)]
    doc["scenes"] = [{"nodes": [6]}]
    add("gltf", "node-fan-1M", None, json.dumps(doc).encode())
    glb = files["glb"]["m.glb"]
    png_at = glb.find(b"\x89PNG")
    for k, junk in enumerate((b"\x00" * 40, b"\xff" * 40, b"IHDR\x7f\xff\xff\xff\x7f\xff\xff\xff")):
        add("glb", f"texture-corrupt-{k}", None, glb[:png_at + 8] + junk + glb[png_at + 8 + len(junk):])
    add("glb", "texture-truncated", None, glb[:png_at + 30] + b"\x00" * (len(glb) - png_at - 30))
    idat = glb.find(b"IDAT")                     # a valid header, a broken stream: fails only when decoded
    for k in range(6):
        add("glb", f"texture-stream-{k}", None, glb[:idat + 6 + k] + b"\xff" * (k + 2) + glb[idat + 8 + 2 * k:])
    # 3MF: mutate the model XML inside the archive
    with zipfile.ZipFile(io.BytesIO(files["3mf"]["m.3mf"])) as z:
        members = {n: z.read(n) for n in z.namelist()}
    model_name = next(n for n in members if n.endswith(".model"))
    xml = members[model_name]

    def rezip(new_xml: bytes) -> bytes:
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            for n, v in members.items():
                z.writestr(n, new_xml if n == model_name else v)
        return buf.getvalue()

    add("3mf", "index-out-of-range", None, rezip(re.sub(rb'v1="\d+"', b'v1="999999"', xml, count=1)))
    add("3mf", "20-digit-index", None, rezip(re.sub(rb'v1="\d+"', b'v1="99999999999999999999"', xml, count=1)))
    add("3mf", "huge-coordinate", None, rezip(re.sub(rb'x="[^"]*"', b'x="3.9e24"', xml)))
    add("3mf", "nan-coordinate", None, rezip(re.sub(rb'x="[^"]*"', b'x="nan"', xml, count=1)))
    add("3mf", "deep-xml", None, rezip(xml.replace(b"<resources>", b"<resources>" + b"<a>" * 5000 + b"</a>" * 5000)))
    add("3mf", "not-xml", None, rezip(b"<model" + xml[:50]))
    objects = ['<object id="0" type="model"><mesh><vertices><vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/>'
               '<vertex x="0" y="1" z="0"/></vertices><triangles><triangle v1="0" v2="1" v3="2"/></triangles></mesh>'
               '</object>']
    for k in range(1, 13):
        kids = "".join(f'<component objectid="{k - 1}" transform="1 0 0 0 1 0 0 0 1 {i} 0 0"/>' for i in range(10))
        objects.append(f'<object id="{k}" type="model"><components>{kids}</components></object>')
    bomb = re.sub(rb"<resources>.*</build>", ("<resources>" + "".join(objects) + '</resources><build>'
                                              '<item objectid="12"/></build>').encode(), xml, flags=re.S)
    add("3mf", "placement-bomb", None, rezip(bomb))
    add("3mf", "inflated-64MB", None, rezip(xml.replace(b"</model>", b" " * (64 << 20) + b"</model>")))
    laughs = b'<!DOCTYPE model [<!ENTITY a "aaaaaaaaaa">' + b"".join(
        f'<!ENTITY {c} "{("&" + p + ";") * 10}">'.encode() for p, c in zip("abcdefgh", "bcdefghi")) + b"]>"
    add("3mf", "billion-laughs", None, rezip(xml.replace(b"?>", b"?>" + laughs, 1)))
    rng = random.Random("3mf-xml")
    for k in range(20):
        _, mutated = _bytes_mutation(xml, rng) if k % 2 else _number_mutation(xml, rng)
        add("3mf", f"xml-mutation-{k}", None, rezip(mutated))
    # OBJ side files: the MTL and the texture
    rng = random.Random("mtl")
    for k in range(12):
        side = dict(files["obj"])
        which = "m.mtl" if k % 2 else "t.png"
        _, side[which] = _number_mutation(side[which], rng) if which == "m.mtl" and k % 4 == 1 \
            else _bytes_mutation(side[which], rng)
        model = side.pop("m.obj")
        cases.append(("obj", f"side-{which}-{k}", {"m.obj": model, **side}))
    return cases


def corpus(per_base: int = 70, seed: int = 13) -> list[tuple[str, str, dict[str, bytes]]]:
    """Every case: (base, mutation, {file name: bytes}); the first file is the model."""
    files = base_files()
    cases = []
    for base, entry in files.items():
        model = next(iter(entry))
        cases.append((base, "unmodified", entry))
        rng = random.Random(f"{seed}-{base}")
        data = entry[model]
        text = base in ("threejs3", "threejs4-buffer", "threejs4-object", "gltf", "obj", "ply-ascii", "off",
                        "stl-ascii")
        is_json = base.startswith("threejs") or base == "gltf"
        for k in range(per_base):
            if is_json and k % 3 == 0:
                label, doc = _json_mutation(json.loads(data), rng)
                mutated = _dump_json(doc)
            elif text and k % 3 == 1:
                label, mutated = _number_mutation(data, rng)
            else:
                label, mutated = _bytes_mutation(data, rng)
            cases.append((base, f"{label}-{k}", {**entry, model: mutated}))
    cases += _special_cases(files)
    return cases


# -- running -------------------------------------------------------------------------


def write_cases(cases, folder: Path) -> list[tuple[str, str, Path]]:
    out = []
    for i, (base, label, entry) in enumerate(cases):
        case_dir = folder / f"{i:05d}"
        case_dir.mkdir(parents=True)
        for name, data in entry.items():
            (case_dir / name).write_bytes(data)
        out.append((base, label, case_dir / next(iter(entry))))
    return out


COMMANDS = ("info", "render", "batch", "animate")


def command_args(command: str, path: Path) -> list[str]:
    """The command line of ``command`` (see :data:`COMMANDS`) on one case: batch in this process
    (``--workers 0``: the case's limits and its peak RSS are the batch's own)."""
    if command == "render":
        return ["render", str(path), "-o", str(path.parent / "_out.png"), "--size", "96x80"]
    if command == "batch":
        return ["batch", str(path), "-o", str(path.parent / "_batch"), "--size", "96x80", "--views", "1",
                "--workers", "0", "--no-progress"]
    if command == "animate":
        return ["animate", str(path), "-o", str(path.parent / "_clip.gif"), "--size", "64x64", "--fps", "4", "-q"]
    return ["info", str(path)]


def refused(command: str, code: int, lines: list[str]) -> bool:
    """Whether a case ended as a clean refusal: exit 2 and one line; a batch's failed image is
    exit 1 and its two summary lines (the batch goes on, the manifest holds the row's error)."""
    if code == 2 and len(lines) == 1:
        return True
    return command == "batch" and code == 1 and len(lines) <= 2 and "images failed" in lines[-1]


def _child(path: Path, out_file: Path, err_file: Path, command: str = "info") -> None:
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))
    out = os.open(out_file, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    err = os.open(err_file, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    os.dup2(out, 1)
    os.dup2(err, 2)
    signal.alarm(TIMEOUT_S)
    code = 70
    try:
        from toonshade.cli import main
        main(command_args(command, path), prog_name="toonshade")
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:            # main() itself must never let one out: count it as a failure
        import traceback
        traceback.print_exc()
        code = 99
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def run(paths: list[tuple[str, str, Path]], jobs: int = 2, command: str = "info") -> list[dict]:
    """Fork a child per case, ``jobs`` at a time, running ``command``; the outcome of every case."""
    import toonshade.cli  # noqa: F401  (imported once, before forking)
    import trimesh  # noqa: F401
    from PIL import Image
    Image.init()
    results: list[dict] = []
    running: dict[int, tuple[int, float]] = {}
    queue = list(range(len(paths)))
    outcome: dict[int, dict] = {}
    while queue or running:
        while queue and len(running) < jobs:
            i = queue.pop(0)
            base, label, path = paths[i]
            sys.stdout.flush()
            sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                _child(path, path.parent / "_stdout", path.parent / "_stderr", command)
            running[pid] = (i, time.perf_counter())
        pid, status, usage = os.wait4(-1, 0)
        if pid not in running:
            continue
        i, start = running.pop(pid)
        base, label, path = paths[i]
        err = (path.parent / "_stderr").read_text(errors="replace")
        lines = err.splitlines()
        entry = {"base": base, "mutation": label, "file": str(path), "seconds": round(time.perf_counter() - start, 3),
                 "peak_mb": round(usage.ru_maxrss / 1024, 1), "stderr": err[-2000:]}
        if os.WIFSIGNALED(status):
            sig = os.WTERMSIG(status)
            entry["outcome"] = "hang" if sig == signal.SIGALRM else f"crash ({signal.Signals(sig).name})"
        else:
            code = os.WEXITSTATUS(status)
            entry["exit"] = code
            if "Traceback" in err:
                entry["outcome"] = f"traceback (exit {code})"
            elif entry["peak_mb"] > PEAK_MB:
                entry["outcome"] = f"peak RSS {entry['peak_mb']:.0f} MB (over {PEAK_MB})"
            elif code == 0:
                entry["outcome"] = "ok"
            elif refused(command, code, lines):
                entry["outcome"] = "refused"
            else:
                entry["outcome"] = f"exit {code} with {len(lines)} lines on stderr"
        outcome[i] = entry
    results = [outcome[i] for i in range(len(paths))]
    return results


def summary(results: list[dict]) -> dict:
    failures = [r for r in results if r["outcome"] not in ("ok", "refused")]
    bases = sorted({r["base"] for r in results})
    return {"cases": len(results), "exit_0": sum(r["outcome"] == "ok" for r in results),
            "exit_2": sum(r["outcome"] == "refused" for r in results), "failures": len(failures),
            "formats": bases, "slowest_s": max((r["seconds"] for r in results), default=0),
            "peak_mb": max((r.get("peak_mb", 0) for r in results), default=0),
            "failed": failures[:20]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", type=Path, default=None, help="write the cases here (default: a temporary folder)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--per-base", type=int, default=70)
    ap.add_argument("--command", choices=COMMANDS, default="info",
                    help="what runs on every case (render: a 96x80 PNG with the default style; batch: one "
                         "view in this process; animate: a 64x64 GIF of the file's clip)")
    ap.add_argument("--bases", default=None, metavar="NAME,...", help="only the cases of these bases")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON on the last line")
    args = ap.parse_args(argv)
    folder = args.dir or Path(tempfile.mkdtemp(prefix="toonshade-hostile-"))
    start = time.perf_counter()
    try:
        if folder.exists() and any(folder.iterdir()):
            shutil.rmtree(folder)
        folder.mkdir(parents=True, exist_ok=True)
        cases = corpus(args.per_base)
        if args.bases:
            cases = [c for c in cases if c[0] in args.bases.split(",")]
        paths = write_cases(cases, folder)
        built = time.perf_counter() - start
        results = run(paths, args.jobs, args.command)
    finally:
        if args.dir is None:
            shutil.rmtree(folder, ignore_errors=True)
    facts = summary(results)
    facts["seconds"] = round(time.perf_counter() - start, 1)
    facts["build_seconds"] = round(built, 1)
    print(f"hostile corpus ({args.command}): {facts['cases']} cases over {len(facts['formats'])} bases "
          f"({', '.join(facts['formats'])}): exit 0 {facts['exit_0']}, exit 2 (one line) {facts['exit_2']}, "
          f"failures {facts['failures']}; {facts['seconds']} s with {args.jobs} jobs, slowest case "
          f"{facts['slowest_s']} s, largest peak RSS {facts['peak_mb']:.0f} MB (limit {PEAK_MB})")
    for f in facts["failed"]:
        print(f"  FAIL {f['base']} {f['mutation']}: {f['outcome']}: {f['stderr'].strip()[-600:]}")
    slow = sorted(results, key=lambda r: -r["seconds"])[:5]
    print("  slowest: " + "; ".join(f"{r['base']} {r['mutation']} {r['seconds']} s" for r in slow))
    if args.json:
        print(json.dumps(facts))
    return 0 if facts["failures"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
