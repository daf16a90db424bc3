"""What the SVG tests check of every file they write: the structure the
issue asks for, and vpype (``vpype read X.svg stat`` in a subprocess)
counting the same paths the file holds."""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

NS = "{http://www.w3.org/2000/svg}"
GROUP_IDS = ("underlay", "hidden", "contours", "creases", "borders", "boundaries")
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e-?\d+)?")


def parse(path) -> ET.Element:
    return ET.fromstring(Path(path).read_text(encoding="utf-8"))


def groups(root: ET.Element) -> dict[str, ET.Element]:
    return {g.get("id"): g for g in root.findall(f"{NS}g")}


def paths(root: ET.Element, group: str | None = None) -> list[ET.Element]:
    if group is None:
        return root.findall(f".//{NS}path")
    g = groups(root).get(group)
    return [] if g is None else g.findall(f"{NS}path")


def centerline_points(d: str) -> np.ndarray:
    """The points of a centre-line path (M, L and implicit lineto pairs, Z)."""
    assert re.fullmatch(r"[MLZ0-9 .\-e]+", d), f"not a centre line: {d[:80]}"
    nums = np.array([float(v) for v in _NUMBER.findall(d)]).reshape(-1, 2)
    if d.rstrip().endswith("Z"):
        nums = np.vstack([nums, nums[:1]])
    return nums


def check_structure(path) -> ET.Element:
    """The rules every SVG we write follows; returns the parsed root."""
    text = Path(path).read_text(encoding="utf-8")
    root = ET.fromstring(text)
    assert root.tag == f"{NS}svg"
    box = [float(v) for v in root.get("viewBox").split()]
    assert len(box) == 4 and box[2] > 0 and box[3] > 0
    assert re.fullmatch(r"\d+(\.\d+)?(px|mm)", root.get("width")), root.get("width")
    ids = [g.get("id") for g in root.findall(f"{NS}g")]
    assert all(i in GROUP_IDS for i in ids), ids
    assert ids == [i for i in GROUP_IDS if i in ids], f"groups out of order: {ids}"
    for p in paths(root):
        assert p.get("stroke-linecap") == "round"
        d = p.get("d")
        assert d and d[0] == "M"
        decimals = [len(n.split(".")[1]) for n in _NUMBER.findall(d) if "." in n]
        assert max(decimals, default=0) <= 2, "coordinates are rounded to 0.01 px"
    if "underlay" not in ids:
        assert "<image" not in text and "base64" not in text, "no raster without --svg-underlay"
    return root


def vpype_path_count(path) -> int:
    """``vpype read PATH stat``'s total path count (skips when vpype is absent)."""
    exe = shutil.which("vpype", path=str(Path(sys.executable).parent)) or shutil.which("vpype")
    if exe is None:
        pytest.skip("vpype is not installed (pip install -e '.[test]')")
    run = subprocess.run([exe, "read", str(path), "stat"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    totals = run.stdout.split("Totals", 1)
    assert len(totals) == 2, run.stdout[-2000:]
    m = re.search(r"Path count:\s*(\d+)", totals[1])
    assert m, run.stdout[-2000:]
    return int(m.group(1))


def check_svg(path) -> ET.Element:
    """Structure, and vpype counts as many paths as the file holds."""
    root = check_structure(path)
    assert vpype_path_count(path) == len(paths(root)), f"vpype and {path} disagree on the paths"
    return root
