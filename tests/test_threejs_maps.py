"""Diffuse textures of three.js materials: mapDiffuse (format 3), map -> textures -> images (Object JSON)."""
from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from PIL import Image

import toonshade

TRI = {"vertices": [0, 0, 0, 1, 0, 0, 0, 1, 0], "faces": [2, 0, 1, 2, 0]}


def png(color=(255, 0, 0, 255), size=(2, 3)) -> bytes:
    out = io.BytesIO()
    Image.new("RGBA", size, color).save(out, format="PNG")
    return out.getvalue()


def test_format3_map_diffuse_is_read_next_to_the_model(tmp_path):
    (tmp_path / "skin.png").write_bytes(png())
    path = tmp_path / "model.js"
    path.write_text(json.dumps({**TRI, "materials": [{"DbgName": "skin", "mapDiffuse": "skin.png"}]}))
    material = toonshade.load(path).materials[0]
    assert material.texture.shape == (3, 2, 4) and material.texture.dtype == np.uint8
    assert material.texture[0, 0].tolist() == [255, 0, 0, 255]
    assert material.extras["mapDiffuse"] == "skin.png"


def test_missing_texture_is_a_warning(tmp_path):
    path = tmp_path / "model.js"
    path.write_text(json.dumps({**TRI, "materials": [{"mapDiffuse": "gone.jpg"}]}))
    with pytest.warns(UserWarning, match=r"model.js: materials\[0\]\.mapDiffuse: texture 'gone.jpg' not found"):
        assert toonshade.load(path).materials[0].texture is None
    with pytest.warns(UserWarning, match="without a folder"):
        toonshade.load(path.read_bytes())


def test_unreadable_texture_is_a_model_error(tmp_path):
    (tmp_path / "bad.png").write_bytes(b"not an image")
    path = tmp_path / "model.js"
    path.write_text(json.dumps({**TRI, "materials": [{"mapDiffuse": "bad.png"}]}))
    with pytest.raises(toonshade.ModelError, match=r"model.js: materials\[0\]\.mapDiffuse: texture 'bad.png' cannot be read"):
        toonshade.load(path)


def test_object_json_map_with_data_url():
    url = "data:image/png;base64," + base64.b64encode(png((0, 0, 255, 255))).decode()
    doc = {"metadata": {"type": "Object"},
           "geometries": [{"uuid": "g", "type": "Geometry", "data": TRI}],
           "materials": [{"uuid": "m", "type": "MeshPhongMaterial", "color": 0xFFFFFF, "map": "t"}],
           "textures": [{"uuid": "t", "image": "i"}],
           "images": [{"uuid": "i", "url": url}],
           "object": {"uuid": "o", "type": "Mesh", "geometry": "g", "material": "m"}}
    mesh = toonshade.load(doc)
    assert mesh.materials[0].texture[0, 0].tolist() == [0, 0, 255, 255]
    doc["textures"][0]["image"] = "nope"
    with pytest.raises(toonshade.ModelError, match=r"textures\[0\]\.image: image 'nope' is not in 'images'"):
        toonshade.load(doc)
    doc["images"][0]["url"] = "data:image/png;base64,@@@"
    doc["textures"][0]["image"] = "i"
    with pytest.raises(toonshade.ModelError, match=r"images\[0\]\.url: texture data: URL is not valid base64"):
        toonshade.load(doc)
