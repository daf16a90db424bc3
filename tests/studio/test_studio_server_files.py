"""What the studio may read from the server's disk (issue 13, item 1).

Side files (MTL, textures) resolve only for models the server opened itself,
only to files in that model's own folder that its original file named, read
into memory when it was opened. The Model tab's text and uploads never name a
server path: every attack below resolves to nothing, with a warning, and no
byte of the file it names shows up anywhere.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from toonshade.mesh import ModelError
from toonshade.studio.config import StudioConfig
from toonshade.studio.models import load_model, open_server_model

from .helpers import session_of, until

SECRET = "SECRET_LINE_42 do not show"
TRI_UV = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"


def _png(path: Path, rgb) -> Path:
    Image.fromarray(np.full((4, 4, 3), rgb, np.uint8)).save(path)
    return path


@pytest.fixture
def model_dir(tmp_path):
    """A model folder as a user keeps one: m.obj naming m.mtl naming tex.png, and files it does not name."""
    d = tmp_path / "models"
    d.mkdir()
    (d / "m.obj").write_text("mtllib m.mtl\nusemtl red\n" + TRI_UV)
    (d / "m.mtl").write_text("newmtl red\nKd 1 0 0\nmap_Kd tex.png\n")
    _png(d / "tex.png", (10, 200, 30))
    (d / "secret.mtl").write_text(SECRET + "\n")                 # a sibling the model does not name
    _png(d / "other.png", (255, 0, 255))
    _png(d / "m.png", (255, 255, 0))                               # a sidecar by name, not used by m.obj
    (tmp_path / "outside.mtl").write_text(SECRET + "\n")           # next to the folder, not in it
    (tmp_path / "evil.mtl").write_text("newmtl x\nKd 0 0 1\n")
    _png(tmp_path / "abs.png", (1, 2, 3))
    return d


def _everything(model) -> str:
    """All text a model carries to the page (notes, material names and extras)."""
    parts = list(model.notes) + [m.name for m in model.mesh.materials]
    parts += [json.dumps(m.extras, default=str) for m in model.mesh.materials]
    return "\n".join(parts)


def _attacks(model_dir: Path, workspace: Path) -> dict[str, str]:
    outside = model_dir.parent
    return {
        "etc/passwd": "mtllib /etc/passwd\nusemtl x\n" + TRI_UV,
        "absolute secret": f"mtllib {outside / 'outside.mtl'}\nusemtl x\n" + TRI_UV,
        "../ secret": "mtllib ../outside.mtl\nusemtl x\n" + TRI_UV,
        "..\\ secret": "mtllib ..\\outside.mtl\nusemtl x\n" + TRI_UV,
        "sibling not named": "mtllib secret.mtl\nusemtl x\n" + TRI_UV,
        "storage secret": f"mtllib {workspace / '.storage_secret'}\nusemtl x\n" + TRI_UV,
        "storage secret ../": "mtllib ../workspace/.storage_secret\nusemtl x\n" + TRI_UV,
        "saved fragment shader as MTL": f"mtllib {workspace / 'fragment.glsl'}\nusemtl x\n" + TRI_UV,
        "absolute evil mtl": f"mtllib {outside / 'evil.mtl'}\nusemtl x\n" + TRI_UV,
    }


def test_an_opened_model_captures_only_what_its_file_names(model_dir):
    model, _ = open_server_model(model_dir / "m.obj")
    assert model.side_files.names() == ["m.mtl", "tex.png"]
    assert model.mesh.materials[0].texture is not None
    assert tuple(model.mesh.materials[0].texture[0, 0, :3]) == (10, 200, 30)


def test_edited_text_of_an_opened_model_names_only_its_captured_files(model_dir, tmp_path):
    model, _ = open_server_model(model_dir / "m.obj")
    workspace = tmp_path / "workspace"
    workspace.mkdir()
    (workspace / ".storage_secret").write_text(SECRET)
    (workspace / "fragment.glsl").write_text(f"newmtl x\nKd 0 1 0\nmap_Kd {tmp_path / 'abs.png'}\n")
    for what, text in _attacks(model_dir, workspace).items():
        edited = load_model(text.encode(), model.name, model.side_files)
        assert all(m.texture is None for m in edited.mesh.materials), what
        assert all(m.color == (1.0, 1.0, 1.0) for m in edited.mesh.materials), what
        shown = _everything(edited)
        assert SECRET not in shown and "root:" not in shown and "Kd 0 1 0" not in shown, what
        assert "not found" in shown, (what, shown)
    sidecar = load_model(TRI_UV.encode(), model.name, model.side_files)    # no usemtl: the m.png convention
    assert all(m.texture is None for m in sidecar.mesh.materials)
    # its own library still works, from memory: a change on disk after opening is not seen
    (model_dir / "m.mtl").write_text("newmtl red\nKd 0 0 1\nmap_Kd other.png\n")
    again = load_model(b"mtllib m.mtl\nusemtl red\n" + TRI_UV.encode(), model.name, model.side_files)
    assert again.mesh.materials[0].color == (1.0, 0.0, 0.0)
    assert tuple(again.mesh.materials[0].texture[0, 0, :3]) == (10, 200, 30)


def test_an_mtl_naming_server_images_textures_nothing(model_dir, tmp_path):
    """The captured MTL is the server's; but an edited OBJ cannot make another MTL or image its own."""
    model, _ = open_server_model(model_dir / "m.obj")
    for ref in (str(tmp_path / "abs.png"), "../abs.png", "other.png"):
        (tmp_path / "evil.mtl").write_text(f"newmtl x\nmap_Kd {ref}\n")
        for lib in (str(tmp_path / "evil.mtl"), "../evil.mtl"):
            edited = load_model(f"mtllib {lib}\nusemtl x\n{TRI_UV}".encode(), model.name, model.side_files)
            assert edited.mesh.materials[0].texture is None, (ref, lib)


def test_uploads_name_no_server_file_in_any_format(model_dir, tmp_path, monkeypatch):
    monkeypatch.chdir(model_dir)            # a relative name must not reach the current directory either
    png_abs = str(tmp_path / "abs.png")
    obj = [f"mtllib {lib}\nusemtl x\n{TRI_UV}" for lib in
           ("/etc/passwd", "m.mtl", "secret.mtl", str(model_dir / "m.mtl"), "../evil.mtl")]
    for text in obj:
        up = load_model(text.encode(), "up.obj")
        assert all(m.texture is None and m.color == (1.0, 1.0, 1.0) for m in up.mesh.materials), text
        assert SECRET not in _everything(up) and "root:" not in _everything(up)
    sidecar = load_model(TRI_UV.encode(), "m.obj")           # m_texture.png style sidecars: none for uploads
    assert all(m.texture is None for m in sidecar.mesh.materials)
    for url in (png_abs, "../abs.png", "tex.png"):
        js = {"metadata": {"formatVersion": 3}, "vertices": [0, 0, 0, 1, 0, 0, 0, 1, 0], "uvs": [[0, 0, 1, 0, 0, 1]],
              "faces": [10, 0, 1, 2, 0, 0, 1, 2], "materials": [{"DbgName": "m", "mapDiffuse": url}]}
        up = load_model(json.dumps(js).encode(), "up.json")
        assert up.mesh.materials[0].texture is None, url
    (tmp_path / "buf.bin").write_bytes(np.array([0, 0, 0, 1, 0, 0, 0, 1, 0], np.float32).tobytes())
    for uri in (str(tmp_path / "buf.bin"), "../buf.bin", "/etc/passwd"):
        gltf = {"asset": {"version": "2.0"}, "buffers": [{"uri": uri, "byteLength": 36}],
                "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
                "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                               "max": [1, 1, 0], "min": [0, 0, 0]}],
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}],
                "scenes": [{"nodes": [0]}]}
        with pytest.raises(ModelError) as info:
            load_model(json.dumps(gltf).encode(), "up.gltf")
        assert "root:" not in str(info.value) and len(str(info.value).splitlines()) == 1


@pytest.mark.asyncio
async def test_the_model_tab_cannot_read_server_files(model_dir, tmp_path):
    """The attacks of the issue through the page: the command line's MODEL, the workspace next to
    it; Save puts an MTL in the workspace as the fragment shader, the Model tab then names it."""
    from .conftest import studio_simulation
    workspace = tmp_path / "workspace"
    config = StudioConfig(workspace=workspace, model=model_dir / "m.obj", show=False)
    async with studio_simulation(config) as (studio, new_user):
        (workspace / ".storage_secret").write_text(SECRET)
        user = new_user()
        await user.open("/")
        s = session_of(studio)
        await until(lambda: s.last_image is not None, what="the first frame")
        assert s.model.mesh.materials[0].texture is not None           # its own texture, captured
        frag = user.find(marker="fragment-editor").elements.pop()
        frag.set_value(f"newmtl x\nKd 0 1 0\nmap_Kd {tmp_path / 'abs.png'}\n")
        user.find(marker="save").click()
        await user.should_see("Success")
        assert (workspace / "fragment.glsl").read_text().startswith("newmtl x")
        editor = user.find(marker="model-editor").elements.pop()
        for what, text in _attacks(model_dir, workspace).items():
            before = s.model
            editor.set_value(text)
            await until(lambda: s.model is not before or s.model_error, what=f"the edit ({what})")
            assert s.model_error is None, (what, s.model_error)
            assert all(m.texture is None and m.color == (1.0, 1.0, 1.0) for m in s.model.mesh.materials), what
            page = "\n".join(s.status_text()) + user.find(marker="model-name").elements.pop().text
            assert SECRET not in page and "root:" not in page and "Kd 0 1 0" not in page, what
            assert "not found" in page, (what, page)
        editor.set_value("mtllib /etc/passwd\nusemtl x\nv 0 0 0\nf 1 2 3\n")      # and as an error
        await until(lambda: s.model_error is not None, what="the model error")
        assert "root:" not in s.model_error and SECRET not in s.model_error
