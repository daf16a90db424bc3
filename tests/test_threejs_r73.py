"""Cross-check: toonshade's format-3 reader against three.js r73's own JSONLoader.

tests/js/r73_load.js runs ``new THREE.JSONLoader().parse(json)`` and
``BufferGeometry.fromGeometry`` (what r73 renders) under Node and dumps every
triangle corner; here the same corners come from ``mesh.<attr>[mesh.indices]``.
All models go to one Node process.
"""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import toonshade
from conftest import MODELS, ROOT, node_or_skip, shared_path
from threejs_models import every_type_models
from toonshade.mesh.threejs3 import is_format3

pytestmark = pytest.mark.node
SCRIPT = ROOT / "tests" / "js" / "r73_load.js"


def run_r73(items: list[dict], tmp_path: Path) -> list[dict]:
    node = node_or_skip()
    src, dst = tmp_path / "in.json", tmp_path / "out.json"
    src.write_text(json.dumps(items))
    subprocess.run([node, str(SCRIPT), str(src), str(dst)], check=True, timeout=300)
    return json.loads(dst.read_text())


def assert_same(mesh: toonshade.Mesh, ref: dict, label: str) -> None:
    assert "error" not in ref, f"{label}: r73 failed: {ref.get('error')}"
    idx = mesh.indices.reshape(-1)
    n = ref["triangles"]
    assert mesh.triangle_count == n, label
    corners = lambda a, k: np.asarray(a, dtype=np.float64).reshape(-1, k)  # noqa: E731
    np.testing.assert_array_equal(mesh.positions[idx], corners(ref["position"], 3), err_msg=f"{label}: positions")
    np.testing.assert_allclose(mesh.normals[idx], corners(ref["normal"], 3), atol=2e-7, rtol=0,
                               err_msg=f"{label}: normals")
    if mesh.colors is None:
        np.testing.assert_array_equal(corners(ref["color"], 3), 1.0, err_msg=f"{label}: colours (white)")
    else:
        np.testing.assert_array_equal(mesh.colors[idx], corners(ref["color"], 3), err_msg=f"{label}: colours")
    assert len(mesh.uv_layers) == len(ref["uv"]), f"{label}: UV layer count"
    for i, (ours, theirs) in enumerate(zip(mesh.uv_layers, ref["uv"])):
        np.testing.assert_array_equal(ours[idx], corners(theirs, 2), err_msg=f"{label}: uvs[{i}]")
    np.testing.assert_array_equal(mesh.material_ids, np.asarray(ref["material"]), err_msg=f"{label}: materials")


def format3_fixtures() -> list[Path]:
    models = shared_path("models")
    found = []
    for path in sorted(models.rglob("*")):
        if path.suffix in (".json", ".js"):
            try:
                if is_format3(json.loads(path.read_text())):
                    found.append(path)
            except ValueError:
                continue
    return found


def test_fixtures_match_r73(tmp_path):
    paths = format3_fixtures()
    assert MODELS / "thesis" / "monkey.json" in paths
    assert len(paths) >= 6
    refs = run_r73([{"path": str(p)} for p in paths], tmp_path)
    for path, ref in zip(paths, refs):
        assert_same(toonshade.load(path, normals="file"), ref, path.name)


def test_every_face_type_matches_r73(tmp_path):
    models = every_type_models()
    refs = run_r73([{"model": m} for m in models], tmp_path)
    for i, (model, ref) in enumerate(zip(models, refs)):
        assert_same(toonshade.load(model, normals="file"), ref, f"generated model {i}")
