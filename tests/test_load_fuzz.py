"""Property test: mutated three.js files give a ModelError or a valid Mesh, nothing else."""
from __future__ import annotations

import copy
import json

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import toonshade
from conftest import MODELS
from threejs_models import make_model

FUZZ = settings(max_examples=200, deadline=5000, suppress_health_check=[HealthCheck.too_slow],
                derandomize=True)


def _base_documents() -> list[dict]:
    docs = [make_model(11, [0, 1, 2, 3, 8, 42, 43, 170, 255, 33], n_uv=2),
            make_model(12, [33] * 6 + [32], n_uv=0, empty_uv_layer=False)]
    cube = MODELS / "threejs" / "cube_fvc.js"
    if cube.exists():
        docs.append(json.loads(cube.read_text()))
    quad = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]
    buffer = {"metadata": {"type": "BufferGeometry"}, "uuid": "g", "type": "BufferGeometry",
              "data": {"attributes": {"position": {"itemSize": 3, "type": "Float32Array", "array": quad},
                                      "uv": {"itemSize": 2, "type": "Float32Array", "array": [0, 0, 1, 0, 1, 1, 0, 1]}},
                       "index": {"type": "Uint16Array", "array": [0, 1, 2, 0, 2, 3]},
                       "groups": [{"start": 0, "count": 3, "materialIndex": 1}]}}
    docs.append(buffer)
    docs.append({"metadata": {"type": "Object"}, "geometries": [buffer,
                 {"uuid": "h", "type": "Geometry", "data": make_model(13, [1, 35], n_uv=1)}],
                 "materials": [{"uuid": "m", "type": "MeshLambertMaterial", "color": 255}],
                 "object": {"uuid": "s", "type": "Scene", "children": [
                     {"uuid": "a", "type": "Mesh", "geometry": "g", "material": "m",
                      "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1]},
                     {"uuid": "b", "type": "Mesh", "geometry": "h", "position": [0, 1, 0],
                      "rotation": [0.1, 0.2, 0.3, "ZXY"], "scale": [1, -1, 1]}]}})
    return docs


BASES = _base_documents()

json_leaf = st.one_of(
    st.none(), st.booleans(), st.integers(-(2 ** 70), 2 ** 70), st.integers(-3, 300),
    st.sampled_from([2 ** 63, -(2 ** 63) - 1, 2 ** 64, 10 ** 400, -(10 ** 400)]),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=5),
)
json_value = st.recursive(json_leaf, lambda inner: st.one_of(st.lists(inner, max_size=6),
                                                              st.dictionaries(st.text(max_size=8), inner, max_size=4)),
                          max_leaves=12)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node[:40]):
            yield from _paths(v, prefix + (i,))


def check(result_or_exc) -> None:
    if isinstance(result_or_exc, Exception):
        assert isinstance(result_or_exc, toonshade.ModelError), repr(result_or_exc)
        return
    mesh = result_or_exc
    v = mesh.vertex_count
    assert mesh.triangle_count > 0
    assert np.isfinite(mesh.positions).all()
    assert int(mesh.indices.max()) < v
    assert mesh.normals is not None and mesh.normals.shape == (v, 3) and np.isfinite(mesh.normals).all()
    assert all(u.shape == (v, 2) and np.isfinite(u).all() for u in mesh.uv_layers)
    assert mesh.colors is None or (mesh.colors.shape == (v, 3) and ((mesh.colors >= 0) & (mesh.colors <= 1)).all())
    assert mesh.material_ids.shape == (mesh.triangle_count,) and mesh.material_ids.min() >= 0
    if mesh.materials:
        assert 0 <= mesh.material_ids.min() and mesh.material_ids.max() < len(mesh.materials)


def attempt(source):
    try:
        return toonshade.load(source, format="threejs")
    except Exception as exc:  # noqa: BLE001 - the property is about which exceptions escape
        return exc


@FUZZ
@given(base=st.sampled_from(range(len(BASES))), data=st.data())
def test_structure_mutations(base, data):
    doc = copy.deepcopy(BASES[base])
    for _ in range(data.draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        path = data.draw(st.sampled_from(paths[1:] or paths))
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        key = path[-1] if path else None
        action = data.draw(st.sampled_from(["replace", "delete", "truncate", "extend"]))
        if key is None:
            break
        if action == "replace":
            parent[key] = data.draw(json_value)
        elif action == "delete":
            del parent[key]
        elif isinstance(parent[key], list) and parent[key]:
            items = parent[key]
            if action == "truncate":
                parent[key] = items[:data.draw(st.integers(0, len(items) - 1))]
            else:
                parent[key] = items + data.draw(st.lists(json_leaf, min_size=1, max_size=5))
    check(attempt(doc))
    try:
        text = json.dumps(doc).encode()            # the same document as bytes (NaN -> invalid JSON)
    except (ValueError, OverflowError):
        return
    check(attempt(text))


@FUZZ
@given(base=st.sampled_from(range(len(BASES))), data=st.data())
def test_byte_mutations(base, data):
    raw = bytearray(json.dumps(BASES[base]).encode())
    for _ in range(data.draw(st.integers(1, 4))):
        at = data.draw(st.integers(0, len(raw) - 1))
        action = data.draw(st.sampled_from(["flip", "insert", "delete", "truncate", "digit"]))
        if action == "flip":
            raw[at] = data.draw(st.integers(0, 255))
        elif action == "insert":
            raw[at:at] = data.draw(st.binary(min_size=1, max_size=4))
        elif action == "delete":
            del raw[at:at + data.draw(st.integers(1, 8))]
        elif action == "digit":
            raw[at:at] = str(data.draw(st.integers(0, 10 ** 12))).encode()
        else:
            del raw[at:]
        if not raw:
            raw = bytearray(b"{")
    check(attempt(bytes(raw)))
