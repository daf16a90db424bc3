"""Generated glTF files that move (skins, morph targets, node animation), written as GLB bytes.

A :class:`Builder` packs numpy arrays into one binary buffer with their
accessors; the makers below build the unit tests' cases with known answers.
"""
from __future__ import annotations

import json
import math
import struct

import numpy as np

FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}


class Builder:
    def __init__(self):
        self.bin = bytearray()
        self.doc = {"asset": {"version": "2.0"}, "buffers": [], "bufferViews": [], "accessors": []}

    def accessor(self, a, component: int = FLOAT, **extra) -> int:
        dtype = {FLOAT: "<f4", UBYTE: "u1", USHORT: "<u2", UINT: "<u4"}[component]
        a = np.asarray(a)
        a2 = a.reshape(len(a), -1)
        raw = a2.astype(dtype).tobytes()
        while len(self.bin) % 4:
            self.bin.append(0)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(raw)})
        self.bin += raw
        acc = {"bufferView": len(self.doc["bufferViews"]) - 1, "componentType": component, "count": len(a2),
               "type": TYPES[a2.shape[1]], **extra}
        if component == FLOAT and a2.shape[1] == 3 and "min" not in extra:
            acc["min"], acc["max"] = a2.min(axis=0).tolist(), a2.max(axis=0).tolist()
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def glb(self) -> bytes:
        while len(self.bin) % 4:
            self.bin.append(0)
        self.doc["buffers"] = [{"byteLength": len(self.bin)}]
        text = json.dumps(self.doc).encode()
        text += b" " * (-len(text) % 4)
        body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(self.bin), b"BIN\x00") + self.bin
        return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + bytes(body)


def cylinder(rings: int = 9, segments: int = 12, height: float = 2.0, radius: float = 0.25):
    """A capped-less tube along +Y: positions, normals, triangle indices."""
    y = np.linspace(0.0, height, rings)
    a = np.linspace(0.0, 2 * math.pi, segments, endpoint=False)
    pos = np.array([[radius * math.cos(t), yy, radius * math.sin(t)] for yy in y for t in a])
    nor = np.array([[math.cos(t), 0.0, math.sin(t)] for _ in y for t in a])
    tri = []
    for r in range(rings - 1):
        for s in range(segments):
            i0, i1 = r * segments + s, r * segments + (s + 1) % segments
            j0, j1 = i0 + segments, i1 + segments
            tri += [[i0, j0, i1], [i1, j0, j1]]
    return pos, nor, np.array(tri)


def bent_cylinder(interpolation: str = "LINEAR", degrees: float = 90.0, rings: int = 9, segments: int = 12) -> bytes:
    """A tube on two joints (the root at the origin, the second at y = 1, its child);
    the second turns about Z from 0 to ``degrees`` over one second (keys at 0, 0.5, 1).
    Weights blend linearly from the root's below y = 0.5 to the second's above y = 1.5."""
    pos, nor, tri = cylinder(rings, segments)
    b = Builder()
    w1 = np.clip(pos[:, 1] - 0.5, 0.0, 1.0)
    weights = np.stack([1 - w1, w1, np.zeros_like(w1), np.zeros_like(w1)], axis=1)
    joints = np.tile([0, 1, 0, 0], (len(pos), 1))
    attrs = {"POSITION": b.accessor(pos), "NORMAL": b.accessor(nor),
             "JOINTS_0": b.accessor(joints, UBYTE), "WEIGHTS_0": b.accessor(weights)}
    idx = b.accessor(tri.reshape(-1, 1), USHORT if len(pos) < 65536 else UINT)
    ibm = np.stack([np.eye(4), np.array([[1, 0, 0, 0], [0, 1, 0, -1], [0, 0, 1, 0], [0, 0, 0, 1.0]])])
    ibm_acc = b.accessor(ibm.transpose(0, 2, 1).reshape(2, 16))               # column-major
    times = np.array([0.0, 0.5, 1.0])
    half = [math.radians(degrees) * k / 2 / 2 for k in range(3)]
    rot = np.array([[0.0, 0.0, math.sin(h), math.cos(h)] for h in half])
    if interpolation == "CUBICSPLINE":
        out = np.stack([np.zeros_like(rot), rot, np.zeros_like(rot)], axis=1).reshape(-1, 4)
    else:
        out = rot
    b.doc.update({
        "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"name": "tube", "mesh": 0, "skin": 0}, {"name": "root", "children": [2]},
                  {"name": "elbow", "translation": [0.0, 1.0, 0.0]}],
        "meshes": [{"primitives": [{"attributes": attrs, "indices": idx}]}],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": ibm_acc}],
        "animations": [{"name": "bend", "samplers": [{"input": b.accessor(times.reshape(-1, 1)),
                                                      "output": b.accessor(out), "interpolation": interpolation}],
                        "channels": [{"sampler": 0, "target": {"node": 2, "path": "rotation"}}]}],
    })
    return b.glb()


def morph_box() -> bytes:
    """A unit box whose one morph target lifts its top four corners by 1; the weight goes
    0 -> 1 over one second (LINEAR), and a second clip steps it (STEP: 0, then 1 at 0.5 s)."""
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    tri = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                    [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    lift = np.where(corners[:, 1:2] > 0.5, [[0.0, 1.0, 0.0]], [[0.0, 0.0, 0.0]])
    b = Builder()
    target = {"POSITION": b.accessor(lift)}
    prim = {"attributes": {"POSITION": b.accessor(corners)}, "indices": b.accessor(tri.reshape(-1, 1), USHORT),
            "targets": [target]}
    t2 = b.accessor(np.array([[0.0], [1.0]]))
    w = b.accessor(np.array([[0.0], [1.0]]))
    b.doc.update({
        "scenes": [{"nodes": [0]}], "nodes": [{"name": "box", "mesh": 0, "translation": [0.0, 0.0, 0.5]}],
        "meshes": [{"primitives": [prim], "weights": [0.0]}],
        "animations": [
            {"name": "grow", "samplers": [{"input": t2, "output": w}],
             "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]},
            {"name": "jump", "samplers": [{"input": b.accessor(np.array([[0.0], [0.5]])),
                                           "output": b.accessor(np.array([[0.0], [1.0]])), "interpolation": "STEP"}],
             "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]},
        ],
    })
    return b.glb()


def moving_boxes() -> bytes:
    """Two boxes under one parent: the parent slides +X by 2 over one second and the child
    box, one unit above, spins a half turn about Y; rigid node animation, no skin."""
    corners = np.array([[x, y, z] for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)], float)
    tri = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                    [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    b = Builder()
    prim = {"attributes": {"POSITION": b.accessor(corners)}, "indices": b.accessor(tri.reshape(-1, 1), USHORT)}
    times = b.accessor(np.array([[0.0], [1.0]]))
    b.doc.update({
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "base", "mesh": 0, "children": [1]}, {"name": "top", "mesh": 0, "translation": [0, 1.5, 0]}],
        "meshes": [{"primitives": [prim]}],
        "animations": [{"name": "slide", "samplers": [
            {"input": times, "output": b.accessor(np.array([[0.0, 0, 0], [2.0, 0, 0]]))},
            {"input": times, "output": b.accessor(np.array([[0, 0, 0, 1.0], [0, 1.0, 0, 0]]))}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}},
                         {"sampler": 1, "target": {"node": 1, "path": "rotation"}}]}],
    })
    return b.glb()


def edited(glb: bytes, change) -> bytes:
    """``glb`` with its JSON document changed by ``change(doc)`` (hostile cases)."""
    n = struct.unpack_from("<I", glb, 12)[0]
    doc = json.loads(glb[20:20 + n])
    change(doc)
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    rest = glb[20 + n:]
    body = struct.pack("<I4s", len(text), b"JSON") + text + rest
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def filmed_boxes() -> bytes:
    """:func:`moving_boxes` with a camera ("dolly") on a node under a crane at (0, 0.5, 6),
    looking down -Z, that tracks +X by 2 over the clip, as the base box slides (its
    translation channel is the base's sampler)."""
    def add(doc):
        doc["cameras"] = [{"type": "perspective", "name": "dolly",
                           "perspective": {"yfov": 0.6, "znear": 0.5, "zfar": 50.0}}]
        doc["nodes"] += [{"name": "crane", "translation": [0.0, 0.5, 6.0], "children": [3]},
                         {"name": "rig", "camera": 0}]
        doc["scenes"][0]["nodes"].append(2)
        doc["animations"][0]["channels"].append({"sampler": 0, "target": {"node": 3, "path": "translation"}})
    return edited(moving_boxes(), add)
