"""Generated three.js format-3 models for the reader tests: every face type,
mixed in one stream, with several UV layers and an empty one."""
from __future__ import annotations

import numpy as np

from toonshade.mesh.facestream import record_layout


def make_record(rng: np.random.Generator, t: int, n_uv: int, sizes: dict) -> list[int]:
    """One face record of type ``t`` with random valid indices."""
    lay = record_layout(t, n_uv)
    rec = [0] * lay.length
    rec[0] = t
    for o in lay.vertices:
        rec[o] = int(rng.integers(sizes["vertices"]))
    if lay.material is not None:
        rec[lay.material] = int(rng.integers(sizes["materials"]))
    for layer, offsets in enumerate(lay.uvs):
        for o in offsets:
            rec[o] = int(rng.integers(sizes["uvs"][layer]))
    if lay.face_normal is not None:
        rec[lay.face_normal] = int(rng.integers(sizes["normals"]))
    for o in lay.vertex_normals or ():
        rec[o] = int(rng.integers(sizes["normals"]))
    if lay.face_color is not None:
        rec[lay.face_color] = int(rng.integers(sizes["colors"]))
    for o in lay.vertex_colors or ():
        rec[o] = int(rng.integers(sizes["colors"]))
    return rec


def make_model(seed: int, types: list[int], n_uv: int = 2, *, n_vertices: int = 12,
               scale: float = 1.0, empty_uv_layer: bool = True) -> dict:
    """A format-3 model whose faces are records of ``types`` in that order.

    ``n_uv`` non-empty UV layers are followed by an empty one (which r73
    does not count). Vertex 0 and 1 coincide, so some triangles are degenerate.
    """
    rng = np.random.default_rng(seed)
    vertices = rng.uniform(-2, 2, (n_vertices, 3)).round(4)
    vertices[1] = vertices[0]
    sizes = {
        "vertices": n_vertices,
        "materials": 3,
        "normals": 7,
        "colors": 5,
        "uvs": [int(rng.integers(3, 9)) for _ in range(n_uv)],
    }
    normals = rng.uniform(-1, 1, (sizes["normals"], 3)).round(5)
    uvs = [rng.uniform(0, 1, (k, 2)).round(5).reshape(-1).tolist() for k in sizes["uvs"]]
    if empty_uv_layer:
        uvs.append([])
    faces: list[int] = []
    for t in types:
        faces += make_record(rng, t, n_uv, sizes)
    return {
        "metadata": {"formatVersion": 3, "generatedBy": "toonshade tests"},
        "scale": scale,
        "vertices": vertices.reshape(-1).tolist(),
        "normals": normals.reshape(-1).tolist(),
        "colors": [int(c) for c in rng.integers(0, 0xFFFFFF, sizes["colors"])],
        "uvs": uvs,
        "faces": faces,
        "materials": [{"DbgName": f"m{i}", "DbgColor": 0x102030 * (i + 1),
                       "colorDiffuse": [0.1 * i, 0.5, 0.9]} for i in range(3)],
    }


def every_type_models() -> list[dict]:
    """One model per face type 0..255 (each mixed with other types), one
    model with all 256 types shuffled, and a long mixed stream."""
    models = []
    rng = np.random.default_rng(2016)
    for t in range(256):
        others = [int(x) for x in rng.integers(0, 256, 3)]
        types = [t, t] + others[:1] + [t] + others[1:] + [t]
        models.append(make_model(t, types, n_uv=1 + t % 3, scale=[1.0, 1.5, 0.25][t % 3]))
    order = [int(x) for x in rng.permutation(256)]
    models.append(make_model(1000, order, n_uv=3))
    models.append(make_model(1001, [int(x) for x in rng.integers(0, 256, 600)], n_uv=2,
                             n_vertices=40, empty_uv_layer=False))
    return models
