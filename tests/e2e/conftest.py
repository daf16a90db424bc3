"""A real studio server (the `toonshade studio` command) and headless Chromium for the e2e tests.

The server runs as its own process on a free port with a temporary workspace,
and is always stopped at the end (terminate, then kill); its render process
exits with it (its pipe closes).
"""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from conftest import ARTIFACTS, ROOT, chromium_or_skip

# Screenshots go to tests/_artifacts/screenshots; with TOONSHADE_UPDATE_SCREENSHOTS=1
# they refresh the README's docs/screenshots (a test run leaves the checkout clean).
SCREENSHOTS = (ROOT / "docs" / "screenshots" if os.environ.get("TOONSHADE_UPDATE_SCREENSHOTS")
               else ARTIFACTS / "screenshots")
CHROMIUM_ARGS = ["--no-sandbox", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--disable-quic"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class StudioServer:
    def __init__(self, workspace: Path, *args: str):
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/"
        self.workspace = workspace
        self.log = workspace.parent / f"studio-{self.port}.log"
        cmd = [sys.executable, "-c", "from toonshade.cli import main; main()", "studio", "--no-browser",
               "--port", str(self.port), "--workspace", str(workspace), *args]
        self._log = open(self.log, "wb")
        # NiceGUI switches to its own screen-test mode when it sees pytest's variable: a real server must not
        env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")}
        self.proc = subprocess.Popen(cmd, stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True, env=env)

    def wait_ready(self, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"studio exited with {self.proc.returncode}:\n{self.output()}")
            try:
                with urllib.request.urlopen(self.url, timeout=2) as r:
                    if r.status == 200:
                        return
            except OSError:
                time.sleep(0.3)
        raise RuntimeError(f"studio did not answer within {timeout} s:\n{self.output()}")

    def output(self) -> str:
        self._log.flush()
        return self.log.read_text("utf-8", "replace")

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(5)
        self._log.close()


@pytest.fixture(scope="module")
def studio(tmp_path_factory):
    server = StudioServer(tmp_path_factory.mktemp("studio") / "workspace")
    try:
        server.wait_ready()
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="module")
def browser():
    path = chromium_or_skip()
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


@pytest.fixture(scope="module")
def screenshots() -> Path:
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    return SCREENSHOTS
