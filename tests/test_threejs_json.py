"""JSON parsing (orjson, json fallback) and structure-based format detection."""
from __future__ import annotations

import json

import numpy as np
import pytest

import toonshade
from conftest import shared_path
from toonshade.mesh import jsonparse

TRI = {"vertices": [0, 0, 0, 1, 0, 0, 0, 1, 0], "faces": [0, 0, 1, 2]}


def test_json_module_fallback_gives_the_same_results(monkeypatch):
    data = shared_path("models", "threejs", "Suzanne.js").read_bytes()
    fast = toonshade.load(data)
    monkeypatch.setattr(jsonparse, "_orjson", None)
    slow = toonshade.load(data)
    np.testing.assert_array_equal(fast.positions[fast.indices], slow.positions[slow.indices])
    with pytest.raises(toonshade.ModelError, match=r"<bytes>: line 2, column 5: invalid JSON"):
        toonshade.load(b'{"faces": [0,\n    ]}', format="threejs")


def test_byte_order_mark_is_skipped():
    mesh = toonshade.load(b"\xef\xbb\xbf" + json.dumps(TRI).encode(), format="threejs")
    assert mesh.triangle_count == 1


@pytest.mark.parametrize("doc, expected", [
    ({"metadata": {"version": 4.4, "type": "BufferGeometry"}, **TRI}, "threejs3"),
    ({"metadata": {"formatVersion": 3}, "data": {"attributes": {"position": {
        "itemSize": 3, "type": "Float32Array", "array": TRI["vertices"]}}}}, "threejs4-buffergeometry"),
    ({"metadata": {"formatVersion": 3.1}, "data": TRI}, "threejs4-geometry"),
    ({"object": {"type": "Mesh", "geometry": "g"},
      "geometries": [{"uuid": "g", "type": "Geometry", "data": TRI}]}, "threejs4-object"),
])
def test_detection_by_structure_not_version(doc, expected):
    assert toonshade.load(doc).source_format == expected


def test_number_arrays_refuse_what_numpy_would_coerce():
    with jsonparse.reading({}):
        for bad in ([1, "2"], [1, True], [1, None], [1, [2]], [1, {"a": 1}]):
            with pytest.raises(toonshade.ModelError, match=r"x: v\[1\]: not a number"):
                jsonparse.number_array(bad, "x", "v")
        assert jsonparse.int_array([1.0, 2], "x", "v").tolist() == [1, 2]
        with pytest.raises(toonshade.ModelError, match=r"x: v\[0\]: integer 18446744073709551615 is too large"):
            jsonparse.int_array(np.array([2 ** 64 - 1], dtype=np.uint64), "x", "v")
