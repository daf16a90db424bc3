"""Bad three.js input: a ModelError naming the file and the place, never a raw exception."""
from __future__ import annotations

import json

import pytest

import toonshade
from conftest import shared_path
from threejs_models import make_model

TRI = {"vertices": [0, 0, 0, 1, 0, 0, 0, 1, 0], "faces": [0, 0, 1, 2]}


def doc(**changes) -> dict:
    out = dict(TRI)
    out.update(changes)
    return {k: v for k, v in out.items() if v is not ...}


def load_error(source, **kw) -> str:
    with pytest.raises(toonshade.ModelError) as info:
        toonshade.load(source, **kw)
    return str(info.value)


@pytest.fixture
def monkey(tmp_path):
    return json.loads(shared_path("models", "thesis", "monkey.json").read_text())


def write(tmp_path, name: str, data) -> str:
    path = tmp_path / name
    path.write_bytes(data if isinstance(data, bytes) else json.dumps(data).encode())
    return str(path)


def record_start(faces: list, record: int) -> int:
    """Walk a stream of type 32/33 records (the thesis export) one by one."""
    p = 0
    for _ in range(record):
        assert faces[p] in (32, 33)
        p += 7 if faces[p] == 32 else 9
    return p


def test_vertex_index_out_of_range_names_file_position_and_record(tmp_path, monkey):
    # record 311 of monkey.json is a type-33 quad: type, 4 vertex indices, 4 normal indices
    start = record_start(monkey["faces"], 311)
    assert monkey["faces"][start] == 33
    monkey["faces"][start + 2] = 99999
    message = load_error(write(tmp_path, "monkey.json", monkey))
    assert message == (f"monkey.json: faces[{start + 2}] (record 311): "
                       "vertex index 99999 out of range (12207 vertices)")


def test_truncated_face_stream(tmp_path, monkey):
    last = record_start(monkey["faces"], 12499)
    monkey["faces"] = monkey["faces"][:-3]
    message = load_error(write(tmp_path, "monkey.json", monkey))
    assert message.startswith(f"monkey.json: faces[{last}] (record 12499): truncated face stream")


@pytest.mark.parametrize("faces, place, text", [
    ([0, 0, 1, 2, 256, 0, 1, 2], r"faces\[4\] \(record 1\)", "unknown bits 0x100"),
    ([0, 0, 1, 2, -1, 0, 1, 2], r"faces\[4\] \(record 1\)", "face type -1 is negative"),
    ([0, 0, 1], r"faces\[0\] \(record 0\)", "truncated face stream: a type-0 record needs 4 values, 3 left"),
    ([1, 0, 1, 2], r"faces\[0\] \(record 0\)", "truncated"),
    ([0, 0, 1, 3], r"faces\[3\] \(record 0\)", r"vertex index 3 out of range \(3 vertices\)"),
    ([0, 0, -1, 2], r"faces\[2\] \(record 0\)", r"vertex index -1 out of range"),
    ([32, 0, 1, 2, 0, 0, 0], r"faces\[4\] \(record 0\)", r"normal index 0 out of range \(0 normals\)"),
    ([16, 0, 1, 2, 4], r"faces\[4\] \(record 0\)", r"face normal index 4 out of range \(0 normals\)"),
    ([64, 0, 1, 2, 1], r"faces\[4\] \(record 0\)", r"face colour index 1 out of range \(0 colours\)"),
    ([128, 0, 1, 2, 0, 0, 0], r"faces\[4\] \(record 0\)", r"colour index 0 out of range \(0 colours\)"),
    ([2, 0, 1, 2, -3], r"faces\[4\] \(record 0\)", r"material index -3 out of range"),
    ([2, 0, 1, 2, 2 ** 31], r"faces\[4\] \(record 0\)", r"material index 2147483648 out of range \(must be in 0"),
    ([0, 0, 1, 2.5], r"faces\[3\]", "not an integer: 2.5"),
    ([0, 0, 1, "2"], r"faces\[3\]", "not an integer: '2'"),
    ([0, 0, 1, None], r"faces\[3\]", "not an integer: None"),
    ([0, 0, 1, [2]], r"faces\[3\]", r"not an integer: \[2\]"),
    ([], "faces", "empty model: no faces"),
])
def test_face_stream_errors(faces, place, text):
    message = load_error(doc(faces=faces))
    assert message.startswith("<dict>: ")
    import re
    assert re.search(place + ": .*" + text, message), message


def test_error_in_a_mixed_stream_found_by_pointer_doubling():
    # 200 records switching type every record: past the run-by-run path
    model = make_model(5, [0, 1] * 100, n_uv=0, empty_uv_layer=False)
    model["faces"][-1] = 999
    assert load_error(model).endswith("vertex index 999 out of range (12 vertices)")
    model["faces"] = model["faces"][:-1]
    assert "truncated face stream" in load_error(model)
    model["faces"][-4] = 4096
    assert "(record 199): face type 4096 has unknown bits" in load_error(model)


def test_empty_uv_layer_before_a_full_one_is_read_as_r73_does():
    # r73 counts the non-empty layers (1) and then reads json.uvs[0], the empty one
    model = {"vertices": TRI["vertices"], "uvs": [[], [0, 0, 1, 1]], "faces": [8, 0, 1, 2, 0, 1, 0]}
    assert load_error(model).endswith("faces[4] (record 0): uv index 0 out of range (0 UVs in uvs[0])")


def test_uv_and_material_indices_checked():
    model = {"vertices": TRI["vertices"], "uvs": [[0, 0, 1, 1], []], "faces": [8, 0, 1, 2, 0, 1, 2],
             "materials": [{"DbgName": "a"}]}
    assert load_error(model).endswith("faces[6] (record 0): uv index 2 out of range (2 UVs in uvs[0])")
    model["faces"] = [2, 0, 1, 2, 1]
    assert load_error(model).endswith("faces[4] (record 0): material index 1 out of range (1 materials)")


@pytest.mark.parametrize("changes, text", [
    ({"vertices": [0, 0, 0, 1, 0, 0, 0, 1]}, "vertices: 8 numbers is not a multiple of 3"),
    ({"vertices": [0, 0, 0, 1, 0, 0, 0, 1, float("nan")]}, "vertices[8]: nan is not a finite number"),
    ({"vertices": [0, 0, 0, 1, 0, 0, 0, float("inf"), 0]}, "vertices[7]: inf is not a finite number"),
    ({"vertices": [0, 0, 0, 1, 0, 0, 0, "1", 0]}, "vertices[7]: not a number: '1'"),
    ({"vertices": [0, 0, 0, 1, 0, 0, 0, True, 0]}, "vertices[7]: not a number: True"),
    ({"vertices": {"x": 1}}, "vertices: expected a list of numbers, got an object"),
    ({"vertices": ...}, "missing key 'vertices' (three.js format 3)"),
    ({"faces": ...}, "missing key 'faces' (three.js format 3)"),
    ({"vertices": [0, 0, 0, 1, 0, 0, 0, 1, 10 ** 400]}, "vertices[8]: " + repr(10 ** 400)[:37] + "... is not a finite number"),
    ({"scale": 10 ** 400}, "scale: expected a finite non-zero number, got " + repr(10 ** 400)[:37] + "..."),
    ({"faces": [0, 0, 1, 2 ** 70]}, f"faces[3]: not an integer: {2 ** 70}"),
    ({"normals": [0, 1]}, "normals: 2 numbers is not a multiple of 3"),
    ({"normals": [0, None, 1]}, "normals[1]: not a number: None"),
    ({"colors": ["red"]}, "colors[0]: not a number: 'red'"),
    ({"uvs": [[0, 0, 1]]}, "uvs[0]: 3 numbers is not a multiple of 2"),
    ({"uvs": "abc"}, "uvs: expected a list of UV layers, got a string"),
    ({"scale": 0}, "scale: expected a finite non-zero number, got 0"),
    ({"scale": "big"}, "scale: expected a finite non-zero number, got 'big'"),
    ({"scale": 1e-320}, "vertices[0]: coordinate / scale 1e-320 is not finite"),
    ({"scale": 1e-300}, "vertices[3]: 1e+300 does not fit a 32-bit float (coordinate / scale 1e-300)"),
    ({"normals": [0, 0, 1e39]}, "normals[2]: 1e+39 does not fit a 32-bit float"),
    ({"materials": [3]}, "materials[0]: expected a material object, got a number"),
    ({"materials": [{"colorDiffuse": [1, 0]}]}, "materials[0].colorDiffuse: expected 3 numbers, got 2"),
    ({"morphTargets": [{"name": "a", "vertices": [0, 0, 0]}]}, "morphTargets[0].vertices: 3 numbers for 3 vertices"),
    ({"influencesPerVertex": 0}, "influencesPerVertex: expected an integer from 1 to 64, got 0"),
])
def test_array_and_key_errors(changes, text):
    message = load_error(doc(**changes))
    assert message == f"<dict>: {text}", message


@pytest.mark.parametrize("data, text", [
    (b'{"vertices": [0, 0, 0],\n "faces": [0, 0, 0 0]}', "line 2, column 20: invalid JSON"),
    (b'{"vertices": [0, 0, NaN], "faces": [0, 0, 0, 0]}', "line 1, column 21: invalid JSON: NaN is not a JSON number"),
    (b'{"vertices": [0, 0, 0], "faces": [0, 0, 0, 0]', "line 1, column 46: invalid JSON"),
    (b'\xff\xfe{}', "line 1, column 1: invalid JSON: not UTF-8 text"),
    (b'', "line 1, column 1: invalid JSON"),
    (b'[1, 2, 3]', "not three.js JSON: the document is a list, not an object"),
    (b'{"metadata": {"formatVersion": 3}}', "not a three.js model"),
    (b'{"vertices": [0, 0, 1e400], "faces": [0, 0, 0, 0]}', "vertices[2]: inf is not a finite number"),
])
def test_bytes_errors_with_line_and_column(tmp_path, data, text):
    message = load_error(write(tmp_path, "bad.json", data))
    assert message.startswith("bad.json: ") and text in message, message


def test_format_forced_on_a_non_json_file(tmp_path):
    path = write(tmp_path, "model.obj", b"v 0 0 0\nf 1 1 1\n")
    assert load_error(path, format="threejs").startswith("model.obj: line 1, column 1: invalid JSON")


def test_deep_nesting_is_an_error_not_a_crash(tmp_path):
    data = b'{"vertices": ' + b"[" * 100_000 + b"]" * 100_000 + b', "faces": []}'
    assert "bad.json: " in load_error(write(tmp_path, "bad.json", data))
