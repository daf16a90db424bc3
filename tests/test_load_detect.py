"""Format detection of toonshade.load from bytes (no extension to go by)."""
import json

import pytest

import toonshade

TRI3 = {"metadata": {"formatVersion": 3}, "vertices": [0, 0, 0, 1, 0, 0, 0, 1, 0], "faces": [0, 0, 1, 2]}


@pytest.mark.parametrize("prefix", [b"", b"\xef\xbb\xbf", b"\n  "])
def test_threejs_json_bytes_with_bom_or_space(prefix):
    mesh = toonshade.load(prefix + json.dumps(TRI3).encode())
    assert mesh.source_format == "threejs3" and mesh.triangle_count == 1


def test_unknown_bytes_name_the_source():
    with pytest.raises(toonshade.ModelError, match=r"^<bytes>: unknown model format"):
        toonshade.load(b"\x00\x01\x02 definitely not a model")
