"""Fast studio tests with NiceGUI's simulated user (no browser, no server socket).

NiceGUI's ``user`` fixture runs a main file or a root function; the studio
also needs its routes, middleware and hooks installed first, so the fixture
here does what ``nicegui.testing.user_simulation`` does, with ``install()``
in between. Only this folder loads it, so other tests are unaffected.
"""
from __future__ import annotations

import os
import sys
import tempfile
from contextlib import asynccontextmanager
from pathlib import Path

import pytest
import pytest_asyncio

from nicegui import core, ui
from nicegui.functions.download import download
from nicegui.functions.navigate import Navigate
from nicegui.functions.notify import notify
from nicegui.storage import Storage
from nicegui.testing.general import nicegui_reset_globals, prepare_simulation
from nicegui.testing.user import User

from toonshade.studio.config import StudioConfig

try:                                   # NiceGUI 4.2 and later build their test client on httpx2
    import httpx2 as httpx
except ImportError:                    # earlier ones on httpx
    import httpx


RETRIES = 100      # tries, 0.1 s apart: what the page shows after a thread (a save, a frame) may take
                   # seconds on a loaded CI machine; NiceGUI's default of 3 (0.3 s) failed there


def _patient(method):
    def wait(self, *args, retries: int = RETRIES, **kwargs):
        return method(self, *args, retries=retries, **kwargs)
    wait.__doc__ = method.__doc__
    return wait


def pytest_configure(config):
    User.should_see = _patient(User.should_see)
    User.should_not_see = _patient(User.should_not_see)
    # NiceGUI's storage goes to a temporary directory, never the working tree
    from nicegui import app
    Storage.path = Path(tempfile.mkdtemp(prefix="toonshade-nicegui-")).resolve()
    app.storage = Storage()


@asynccontextmanager
async def studio_simulation(config: StudioConfig):
    from toonshade.studio.app import install
    modules = dict(sys.modules)
    try:
        async with _simulation(config, install) as result:
            yield result
    finally:
        # NiceGUI's reset drops the page function's modules (toonshade.*) from sys.modules so that a
        # main file can be re-run; the rest of the test session must keep the same toonshade modules
        for name, module in modules.items():
            sys.modules.setdefault(name, module)


@asynccontextmanager
async def _simulation(config: StudioConfig, install):
    with nicegui_reset_globals():
        os.environ["NICEGUI_USER_SIMULATION"] = "true"
        try:
            prepare_simulation()
            studio = install(config)
            ui.run(storage_secret="simulated secret")
            async with core.app.router.lifespan_context(core.app):
                def new_user() -> User:
                    return User(httpx.AsyncClient(transport=httpx.ASGITransport(core.app), base_url="http://127.0.0.1:8765"))
                yield studio, new_user
        finally:
            os.environ.pop("NICEGUI_USER_SIMULATION", None)
            ui.navigate = Navigate()
            ui.notify = notify
            ui.download = download


@pytest.fixture
def studio_config(tmp_path) -> StudioConfig:
    return StudioConfig(workspace=tmp_path / "workspace", show=False, watchdog_s=3.0)


@pytest_asyncio.fixture
async def studio_app(studio_config):
    async with studio_simulation(studio_config) as (studio, new_user):
        yield studio, new_user


@pytest_asyncio.fixture
async def user(studio_app) -> User:
    studio, new_user = studio_app
    u = new_user()
    yield u
