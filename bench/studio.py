"""Studio performance: frames per second delivered to the browser in Animate,
and the latency from an edit in the fragment shader to the updated frame.

Goals (issue 5): >= 20 fps delivered for the thesis monkey at 640x480, and
<= 150 ms edit-to-frame, on a 2-core CPU machine (Mesa llvmpipe).

It runs the real `toonshade studio` server and headless Chromium, for each
frame format (JPEG, PNG) and transport (base64 data URL over the websocket,
binary HTTP route), and counts `load` events of the preview image in the page.

    .venv/bin/python bench/studio.py [--seconds 5] [--trials 12] [--only jpeg:data]
"""
from __future__ import annotations

import argparse
import os
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MONKEY = Path(os.environ.get("TOONSHADE_SHARED", ROOT.parent / "shared")) / "models" / "thesis" / "monkey.json"
ARGS = ["--no-sandbox", "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--no-first-run", "--disable-quic"]

PAGE_HOOKS = """
() => {
  const img = document.querySelector('.ts-image img');
  window.tsLoads = [];
  img.addEventListener('load', () => window.tsLoads.push(performance.now()));
  document.addEventListener('keydown', () => { window.tsKeyAt = performance.now(); }, true);
  const box = document.querySelector('.ts-preview');
  box.style.flex = 'none'; box.style.width = '640px'; box.style.height = '480px';
}
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(fmt: str, transport: str, workspace: Path) -> tuple[subprocess.Popen, str]:
    port = free_port()
    cmd = [sys.executable, "-c", "from toonshade.cli import main; main()", "studio", str(MONKEY), "--no-browser",
           "--port", str(port), "--workspace", str(workspace), "--frame-format", fmt, "--transport", transport]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    url = f"http://127.0.0.1:{port}/"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=2):
                return proc, url
        except OSError:
            if proc.poll() is not None:
                raise SystemExit(f"studio exited with {proc.returncode}")
            time.sleep(0.3)
    raise SystemExit("studio did not start")


def stop_server(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)


def natural_size(page) -> tuple[int, int]:
    return tuple(page.eval_on_selector(".ts-image img", "e => [e.naturalWidth, e.naturalHeight]"))


def measure(browser, url: str, seconds: float, trials: int) -> dict:
    ctx = browser.new_context(viewport={"width": 1400, "height": 900})
    page = ctx.new_page()
    page.goto(url)
    page.wait_for_function("document.querySelector('.ts-image img') && document.querySelector('.ts-image img').src")
    page.evaluate(PAGE_HOOKS)
    deadline = time.monotonic() + 20
    while natural_size(page) != (640, 480):
        if time.monotonic() > deadline:
            raise SystemExit(f"the preview did not become 640x480 (is {natural_size(page)})")
        time.sleep(0.1)

    # -- Animate: frames delivered (loaded by the page) per second
    page.get_by_role("button", name="Animate").click()
    time.sleep(1.0)                                       # warm-up
    n0 = page.evaluate("window.tsLoads.length")
    t0 = time.monotonic()
    time.sleep(seconds)
    n1 = page.evaluate("window.tsLoads.length")
    fps = (n1 - n0) / (time.monotonic() - t0)
    page.get_by_role("button", name="Stop").click()
    time.sleep(0.8)
    size = natural_size(page)

    # -- edit-to-frame: one keystroke replaces a digit of the base colour
    page.get_by_role("tab", name="Fragment shader").click()
    page.locator(".ts-fragment .cm-line", has_text="baseColor = vec3").first.click()
    page.keyboard.press("End")
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("ArrowLeft")                      # after the last digit of "0.5);"
    time.sleep(0.5)
    latencies = []
    for k in range(trials):
        page.keyboard.press("Shift+ArrowLeft")
        time.sleep(0.05)
        before = page.evaluate("window.tsLoads.length")
        page.keyboard.type("9" if k % 2 == 0 else "5")    # alternately 9 and 5: a valid shader, another colour
        page.wait_for_function(f"window.tsLoads.length > {before}", timeout=10000)
        latencies.append(page.evaluate(f"window.tsLoads[{before}] - window.tsKeyAt"))
        time.sleep(0.3)
    info = page.locator(".ts-frame-info").inner_text()
    ctx.close()
    return {"fps": fps, "size": size, "latency_median": statistics.median(latencies),
            "latency_max": max(latencies), "info": info}


def render_only(fmt: str, frames: int = 60) -> tuple[float, float]:
    """Frames per second and median ms of the render process alone (no page): the ceiling."""
    import asyncio

    from toonshade.studio.app import default_shaders
    from toonshade.studio.models import load_model
    from toonshade.studio.view import View
    from toonshade.studio.worker import FrameRequest, RenderWorker

    model = load_model(MONKEY.read_bytes(), MONKEY.name)

    async def run() -> tuple[float, float]:
        worker = RenderWorker().start()
        try:
            req = FrameRequest(session="bench", mesh_key=model.key, mesh=model.mesh, width=640, height=480,
                               shaders=default_shaders(), camera=View().camera(model.mesh, 640 / 480), format=fmt)
            await worker.render(req)
            times = []
            t0 = time.perf_counter()
            for k in range(frames):
                req.yaw = k * 3.0
                r = await worker.render(req)
                times.append(r.render_ms + r.encode_ms)
            return frames / (time.perf_counter() - t0), statistics.median(times)
        finally:
            worker.close()

    return asyncio.run(run())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=5.0, help="length of the Animate measurement")
    ap.add_argument("--trials", type=int, default=12, help="edits timed")
    ap.add_argument("--only", action="append", help="format:transport, e.g. jpeg:data (repeatable)")
    args = ap.parse_args()
    if not MONKEY.exists():
        raise SystemExit(f"{MONKEY} is missing (../shared/models/thesis/monkey.json)")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("chromium is not installed (apt-get install chromium)")
    configs = [tuple(c.split(":")) for c in args.only] if args.only else \
        [("jpeg", "data"), ("jpeg", "route"), ("png", "data"), ("png", "route")]
    from playwright.sync_api import sync_playwright

    print(f"studio bench: {MONKEY.name}, preview 640x480, {os.cpu_count()} CPUs, "
          f"Animate {args.seconds:g} s, {args.trials} edits; load average before: "
          + " ".join(f"{x:.1f}" for x in os.getloadavg()))
    for fmt in sorted({f for f, _ in configs}):
        fps, ms = render_only(fmt)
        print(f"render process alone ({fmt}): {fps:.1f} frames/s, {ms:.1f} ms render+encode per frame (median)")
    print(f"{'format':6} {'transport':9} {'fps delivered':>13} {'edit->frame median':>19} {'max':>7}  last frame")
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=ARGS)
        try:
            for fmt, transport in configs:
                proc, url = start_server(fmt, transport, Path(tmp) / f"{fmt}-{transport}")
                try:
                    r = measure(browser, url, args.seconds, args.trials)
                finally:
                    stop_server(proc)
                print(f"{fmt:6} {transport:9} {r['fps']:13.1f} {r['latency_median']:16.0f} ms {r['latency_max']:4.0f} ms"
                      f"  {r['size'][0]}x{r['size'][1]}, {r['info'].split(' · drag')[0]}")
        finally:
            browser.close()
    print("load average after: " + " ".join(f"{x:.1f}" for x in os.getloadavg()))
    print("goals: >= 20 fps delivered, <= 150 ms edit-to-frame")


if __name__ == "__main__":
    main()
