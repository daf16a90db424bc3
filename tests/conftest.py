"""Shared test helpers: where the fixtures are, and clean skips when they are not."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

# a uniform name no shader declares raises (toonshade.gl.program.set_uniform)
os.environ.setdefault("TOONSHADE_DEBUG", "1")

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("TOONSHADE_SHARED", ROOT.parent / "shared"))
MODELS = SHARED / "models"
ARTIFACTS = ROOT / "tests" / "_artifacts"     # images written by tests, for people to look at


def shared_path(*parts: str) -> Path:
    """A path under ../shared, or skip the test with a printed reason."""
    path = SHARED.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"fixture {path} not present (../shared is absent on this machine)")
    return path


@pytest.fixture
def models_dir() -> Path:
    return shared_path("models")


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS


def node_or_skip() -> str:
    node = shutil.which("node")
    if node is None:
        pytest.skip("Node.js is not installed: the three.js r73 cross-check cannot run")
    if not (ROOT / "tests" / "js" / "node_modules" / "three").exists():
        pytest.skip("three@0.73.0 is not installed in tests/js (run `make test`, which runs npm install)")
    return node


def chromium_or_skip() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("Chromium is not installed: browser tests cannot run (make test installs it as root)")


@pytest.fixture(scope="session")
def renderer():
    """One headless Renderer for a whole test session (its context is made
    current per call, so tests may share it)."""
    from toonshade import Renderer
    r = Renderer(64, 64)
    yield r
    r.close()
