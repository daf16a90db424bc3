"""The Model tab's normals, crease angle and up axis: they change the mesh the render process
draws, hostile values are refused in one line, they are saved and restored; the thesis style
and the user shaders load r73's normals by default, as the CLI does; framing warnings."""
from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import toonshade
from toonshade.cli.options import load_kwargs
from toonshade.mesh.load import normals_for
from toonshade.studio.config import StudioConfig
from toonshade.studio.model_options import ModelOptionError, ModelOptions
from toonshade.studio.render_child import Painter
from toonshade.studio.worker import FrameResult
from toonshade.studio.workspace import Workspace, WorkspaceError, WorkspaceStore
from toonshade.styles import resolve_style

from .helpers import draw_with_shaders, session_of, until


def stretched_sphere(n: int = 16, m: int = 10) -> str:
    """An OBJ with no normals, 3 long along Z and 1 across: its normals and up axis show in the mesh."""
    vs, fs = [], []
    for i in range(m + 1):
        t = math.pi * i / m
        for j in range(n):
            p = 2 * math.pi * j / n
            vs.append((0.5 * math.sin(t) * math.cos(p), 0.5 * math.sin(t) * math.sin(p), 1.5 * math.cos(t)))
    for i in range(m):
        for j in range(n):
            a, b = i * n + j, i * n + (j + 1) % n
            fs += [(a, a + n, b), (b, a + n, b + n)]
    return "".join(f"v {x:.5f} {y:.5f} {z:.5f}\n" for x, y, z in vs) + \
        "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in fs)


@pytest.fixture
def studio_config(tmp_path) -> StudioConfig:
    """The studio opens the generated model (the command line's MODEL)."""
    model = tmp_path / "long.obj"
    model.write_text(stretched_sphere())
    return StudioConfig(workspace=tmp_path / "workspace", show=False, watchdog_s=3.0, model=str(model))


def extent(mesh) -> np.ndarray:
    lo, hi = mesh.bounds()
    return np.round(np.asarray(hi) - np.asarray(lo), 3)


class Drawn:
    """Records the meshes the tab asks the render process to draw."""

    def __init__(self, studio, monkeypatch):
        self.requests = []
        original = studio.workers.render

        async def render(req):
            self.requests.append((req.mesh_key, req.mesh))
            return await original(req)
        monkeypatch.setattr(studio.workers, "render", render)

    def mesh(self, key):
        for k, mesh in reversed(self.requests):
            if k == key:
                return mesh
        return None


async def drawn_now(s, drawn: Drawn):
    """Wait until the tab's model is read with its options and a frame of it was asked for."""
    await until(lambda: s.model.load == s.load_kwargs(), what="the model read with the tab's options")
    s.request()
    await until(lambda: drawn.mesh(s.model.key) is not None, what="a frame of that model")
    return drawn.mesh(s.model.key)


# -- the rule, shared with the CLI

def test_the_normals_default_to_the_style_s_and_the_cli_uses_the_same_rule():
    assert normals_for(None, resolve_style("cel")) == "auto"
    assert normals_for(None, resolve_style("thesis")) == "file"
    assert normals_for(None, resolve_style("thesis-original")) == "file"
    assert normals_for(None, None, user_shaders=True) == "file"
    assert normals_for("smooth", resolve_style("thesis")) == "smooth"
    assert normals_for(None, None) == "auto"
    assert load_kwargs({}, None, user_shaders=True)["normals"] == "file"
    assert load_kwargs({"normals": "flat"}, resolve_style("thesis"))["normals"] == "flat"
    options = ModelOptions()
    assert options.load_kwargs(None)["normals"] == "file"                  # the user shaders
    assert options.load_kwargs(resolve_style("thesis"))["normals"] == "file"
    assert options.load_kwargs(resolve_style("cel"))["normals"] == "auto"
    assert ModelOptions(normals="smooth").load_kwargs(resolve_style("thesis"))["normals"] == "smooth"


@pytest.mark.parametrize("name, value, says", [
    ("normals", "../../etc/passwd", "normals"), ("normals", ["auto"], "normals"), ("normals", 3, "normals"),
    ("normals", "AUTO", "normals"),
    ("crease_angle", -1, "crease angle"), ("crease_angle", 181, "crease angle"),
    ("crease_angle", math.nan, "crease angle"), ("crease_angle", math.inf, "crease angle"),
    ("crease_angle", "40", "crease angle"), ("crease_angle", True, "crease angle"),
    ("crease_angle", 10 ** 5000, "crease angle"), ("crease_angle", {"x": 1}, "crease angle"),
    ("up", "+z", "up"), ("up", "w", "up"), ("up", "z" * 100_000, "up"), ("up", object(), "up"),
    ("__class__", "auto", "unknown model option"),
], ids=lambda v: type(v).__name__ if not isinstance(v, str) else v[:20])
def test_hostile_values_are_refused_in_one_short_line(name, value, says):
    with pytest.raises(ModelOptionError) as info:
        ModelOptions().with_value(name, value)
    text = str(info.value)
    assert text.startswith(says) and "\n" not in text and len(text) < 160, text


def test_the_values_taken_and_the_defaults():
    o = ModelOptions().with_value("normals", "flat").with_value("crease_angle", 30).with_value("up", "-z")
    assert o == ModelOptions("flat", 30.0, "-z")
    assert o.with_value("normals", "default").with_value("up", "").with_value("crease_angle", None) == ModelOptions()
    assert ModelOptions().with_value("crease_angle", 0).crease_angle == 0.0
    assert ModelOptions().with_value("crease_angle", 180).crease_angle == 180.0


def test_saved_and_restored_and_older_workspaces_still_open(tmp_path):
    store = WorkspaceStore(tmp_path / "ws")
    ws = Workspace(vertex="v", fragment="f", model_text="v 0 0 0\n", model_options=ModelOptions("smooth", 25.0, "z"))
    store.save(ws, "b1")
    back = store.load("b1")
    assert back.model_options == ModelOptions("smooth", 25.0, "z")
    assert json.loads((tmp_path / "ws" / "workspace.json").read_text())["model_options"] == \
        {"normals": "smooth", "crease_angle": 25.0, "up": "z"}
    old = {"vertex": "v", "fragment": "f", "model_text": "v 0 0 0\n"}
    assert Workspace.from_json(old, "old").model_options == ModelOptions()
    for bad in ({"normals": "sharp"}, {"up": 5}, {"crease_angle": 1e9}, ["auto"], {"path": "/etc"}):
        with pytest.raises(WorkspaceError, match="^hand-edited: "):
            Workspace.from_json({**old, "model_options": bad}, "hand-edited")


# -- through the page: the controls change what the render process draws

@pytest.mark.asyncio
async def test_normals_and_crease_angle_controls_reload_the_mesh_that_is_drawn(user, studio_app, monkeypatch):
    studio, _ = studio_app
    drawn = Drawn(studio, monkeypatch)
    await user.open("/")
    s = session_of(studio)
    assert s.style_name == "cel" and s.model.name == "long.obj"
    auto = await drawn_now(s, drawn)
    assert s.model.load["normals"] == "auto" and not auto.normals_from_file
    user.find(marker="model-normals").elements.pop().set_value("file")       # r73's: flat where a file has none
    await until(lambda: s.model.load["normals"] == "file", what="file normals")
    flat_file = await drawn_now(s, drawn)
    assert flat_file.vertex_count > 3 * auto.vertex_count, (flat_file.vertex_count, auto.vertex_count)
    assert flat_file.triangle_count == auto.triangle_count
    user.find(marker="model-normals").elements.pop().set_value("smooth")
    smooth = await drawn_now(s, drawn)
    user.find(marker="model-crease").elements.pop().set_value(0)             # smooth split at every edge: flat
    await until(lambda: s.model.load["crease_angle"] == 0.0, what="crease angle 0")
    creased = await drawn_now(s, drawn)
    assert creased.vertex_count > 3 * smooth.vertex_count
    assert "normals: smooth, split at 0°" in studio_summary(s), studio_summary(s)
    assert s.unsaved


def studio_summary(s) -> str:
    from toonshade.studio.models import summary
    return summary(s.model)


@pytest.mark.asyncio
async def test_the_up_control_turns_the_model(user, studio_app, monkeypatch):
    studio, _ = studio_app
    drawn = Drawn(studio, monkeypatch)
    await user.open("/")
    s = session_of(studio)
    as_stored = await drawn_now(s, drawn)
    assert list(extent(as_stored)) == [1.0, 1.0, 3.0]
    assert s.model.file_up == "y"
    user.find(marker="model-up").elements.pop().set_value("z")
    await until(lambda: s.model.load["up"] == "z", what="up z")
    upright = await drawn_now(s, drawn)
    assert list(extent(upright)) == [1.0, 3.0, 1.0]                          # Z up: its long axis on screen's up
    user.find(marker="model-up").elements.pop().set_value("default")
    await until(lambda: s.model.load["up"] is None, what="the file's up again")
    assert list(extent(await drawn_now(s, drawn))) == [1.0, 1.0, 3.0]


def browser_sends(element, args) -> None:
    """What a browser's ``update:modelValue`` message with these ``args`` does to a widget."""
    listeners = [lid for lid, ear in element._event_listeners.items() if ear.type == "update:modelValue"]
    assert listeners, element
    for lid in listeners:
        element._handle_event({"listener_id": lid, "args": args})


@pytest.mark.asyncio
async def test_hostile_values_from_the_controls_leave_the_model_and_say_so(user, studio_app):
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    await until(lambda: s.model.load == s.load_kwargs(), what="the model")
    before = s.model
    crease = user.find(marker="model-crease").elements.pop()
    for bad in ("500", "-3", "1e400", "nan", "abc", ["4"], {"value": 1}):
        s.option_error = None
        browser_sends(crease, bad)                 # NiceGUI's own parsing refuses some; the studio the rest
        assert s.model_options.crease_angle is None, bad
        if bad in ("500", "-3"):
            assert s.option_error.startswith("crease angle: expected degrees from 0 to 180"), s.option_error
    errors = user.find(marker="errors").elements.pop()
    assert errors.text.startswith("model option crease angle") and "\n" not in errors.text, errors.text
    for marker in ("model-normals", "model-up"):
        select = user.find(marker=marker).elements.pop()
        for bad in ("../../etc/passwd", {"value": 99}, {"value": "x"}, ["z"]):
            browser_sends(select, bad)
            assert s.model_options == ModelOptions(), (marker, bad)
    for name, bad in (("normals", "/etc/passwd"), ("up", {"$gt": ""}), ("side_files", "x"),
                      ("crease_angle", math.nan), ("crease_angle", math.inf)):
        assert s.set_model_option(name, bad) is False
        assert "\n" not in s.option_error
    assert s.model is before and s.model_options == ModelOptions()
    assert s.set_model_option("normals", "flat") is True and s.option_error is None
    await until(lambda: s.model.load["normals"] == "flat", what="a good value after the bad ones")


@pytest.mark.asyncio
async def test_thesis_and_the_user_shaders_load_r73_normals_and_the_choice_is_saved(user, studio_app):
    studio, new_user = studio_app
    await user.open("/")
    s = session_of(studio)
    await until(lambda: s.model.load.get("normals") == "auto", what="cel: auto normals")
    user.find(marker="top-style").elements.pop().set_value("thesis")
    await until(lambda: s.model.load.get("normals") == "file", what="thesis: the file's normals (r73)")
    assert s.model_options.normals is None                                   # left at its default
    await until(lambda: s.last_image is not None, what="a thesis frame")
    await draw_with_shaders(user, session=s)
    assert s.model.load["normals"] == "file"
    user.find(marker="model-up").elements.pop().set_value("-x")
    user.find(marker="model-normals").elements.pop().set_value("smooth")
    await until(lambda: s.model.load == {"normals": "smooth", "crease_angle": None, "up": "-x"}, what="the choice")
    user.find(marker="save").click()
    await until(lambda: not s.unsaved, what="saved")
    assert s.framing is None                                                 # the fit camera frames it
    s.close()
    other = new_user()                                                       # another browser: the directory's save
    await other.open("/")
    t = next(x for x in studio.sessions if x is not s)
    assert t.model_options == ModelOptions("smooth", None, "-x") and t.style_name == "editor"
    await until(lambda: t.model.load == {"normals": "smooth", "crease_angle": None, "up": "-x"}, what="restored")
    assert other.find(marker="model-up").elements.pop().value == "-x"
    assert other.find(marker="model-normals").elements.pop().value == "smooth"


# -- framing warnings

def far_away_spot():
    mesh = toonshade.examples.load("spot")
    mesh.positions = mesh.positions + np.array([50.0, 0.0, 0.0], dtype=mesh.positions.dtype)
    return mesh


class ThesisCamera(Painter):
    """The render process's painter with the thesis camera (the studio's own uses the fit camera)."""

    @staticmethod
    def render_kwargs(req, shaders):
        return {**Painter.render_kwargs(req, shaders), "camera": "thesis"}


def request(style="thesis", shaders=None) -> dict:
    return {"mesh_key": "k", "width": 64, "height": 48, "style": style, "yaw": 0.0, "pitch": 0.0, "zoom": 1.0,
            "shaders": shaders, "fallback": None, "format": "png", "options": {}}


def test_the_render_process_returns_framing_warnings_instead_of_printing_them():
    painter = ThesisCamera()
    painter.keep_mesh("k", far_away_spot())
    with warnings.catch_warnings(record=True) as leaked:
        warnings.simplefilter("always")
        reply = painter.render(request())
    assert reply["ok"] and reply["image"]
    assert len(reply["warnings"]) == 1 and "--camera fit" in reply["warnings"][0], reply["warnings"]
    assert not [w for w in leaked if issubclass(w.category, toonshade.camera.FramingWarning)]


def test_the_studio_s_fit_camera_draws_thesis_and_user_shaders_without_framing_warnings():
    from toonshade.protocol import default_shaders
    painter = Painter()
    painter.keep_mesh("k", far_away_spot())
    with warnings.catch_warnings(record=True) as leaked:
        warnings.simplefilter("always")
        for req in (request("thesis"), request("thesis-original"), request("thesis", default_shaders("thesis"))):
            reply = painter.render(req)
            assert reply["ok"] and reply["warnings"] == [], reply.get("error")
    assert not leaked, [str(w.message) for w in leaked]


@pytest.mark.asyncio
async def test_a_framing_warning_is_shown_once_in_the_status_not_per_frame(user, studio_app):
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    await until(lambda: s.last_image is not None, what="a frame")
    shown, toasts = [], []
    s.show_status = lambda: shown.append(list(s.status_text()))
    s.notify = lambda text, kind: toasts.append(text)
    req = s.frame_request()
    text = "long: outside the view (the fit camera frames it: --camera fit)"
    for _ in range(5):
        s._take(req, FrameResult(ok=True, image=s.last_image, used="requested", warnings=[text]))
    assert len(shown) == 1 and f"framing: {text}" in shown[0] and not toasts
    s._take(req, FrameResult(ok=True, image=s.last_image, used="requested"))
    assert len(shown) == 2 and s.framing is None and not any("framing" in line for line in shown[1])
