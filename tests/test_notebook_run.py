"""examples/quickstart.ipynb run by a real kernel (nbclient + ipykernel), and
its HTML export (nbconvert) opened in headless Chromium."""
from __future__ import annotations

import base64
import os
import sys

import pytest

from conftest import ROOT, chromium_or_skip

NOTEBOOK = ROOT / "examples" / "quickstart.ipynb"


def _need(module: str):
    return pytest.importorskip(module, reason=f"{module} is not installed (pip install 'toonshade[notebook]')")


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    nbformat = _need("nbformat")
    nbclient = _need("nbclient")
    _need("ipykernel")
    _need("jupyter_rfb")
    from jupyter_client.kernelspec import NATIVE_KERNEL_NAME
    workdir = tmp_path_factory.mktemp("notebook")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    # the kernel is this interpreter (the venv's), whatever kernelspecs the machine has
    from jupyter_client.manager import KernelManager
    km = KernelManager(kernel_name=NATIVE_KERNEL_NAME)
    km.kernel_cmd = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    client = nbclient.NotebookClient(nb, km=km, timeout=120, resources={"metadata": {"path": str(workdir)}})
    client.execute(env={**os.environ, "PYTHONUNBUFFERED": "1"})
    nbformat.write(nb, workdir / "quickstart.ipynb")
    return nb, workdir


def _code_cells(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


def test_every_cell_runs_and_image_cells_carry_png(executed):
    nb, workdir = executed
    cells = _code_cells(nb)
    assert len(cells) >= 8
    for cell in cells:
        assert cell.get("execution_count"), cell.source
        errors = [o for o in cell.outputs if o.output_type == "error"]
        assert not errors, (cell.source, errors)
        stderr = "".join(o.get("text", "") for o in cell.outputs if o.get("name") == "stderr")
        assert "Traceback" not in stderr and "Warning" not in stderr, (cell.source, stderr)

    def pngs(cell):
        return [base64.b64decode(o.data["image/png"]) for o in cell.outputs if "image/png" in o.get("data", {})]

    image_cells = [c for c in cells if "toonshade.show(" in c.source and "turns=" not in c.source
                   or "snapshot()" in c.source]
    assert len(image_cells) >= 4
    for cell in image_cells:
        found = pngs(cell)
        assert found and all(p.startswith(b"\x89PNG") and len(p) > 2000 for p in found), cell.source
    styles = next(c for c in cells if "for style in" in c.source)
    assert len(pngs(styles)) == 3
    mesh_cell = next(c for c in cells if c.source.rstrip().endswith("\nmesh"))
    html = "".join(o.data.get("text/html", "") for o in mesh_cell.outputs if "data" in o)
    assert "<table" in html and "data:image/png;base64," in html
    spin = next(c for c in cells if "turns=" in c.source)
    html = "".join(o.data.get("text/html", "") for o in spin.outputs if "data" in o)
    assert "<video" in html and "data:video/mp4;base64," in html
    viewer = next(c for c in cells if "toonshade.Viewer(" in c.source)
    bundles = [o.data for o in viewer.outputs if "data" in o]
    assert any("application/vnd.jupyter.widget-view+json" in b and "image/png" in b for b in bundles)
    assert (workdir / "spot-cel.png").stat().st_size > 2000


def test_html_export_shows_the_images_in_chromium(executed, artifacts):
    nb, workdir = executed
    nbconvert = _need("nbconvert")
    sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed")
    chromium = chromium_or_skip()
    from r73_reference import CHROMIUM_ARGS
    body, _ = nbconvert.HTMLExporter().from_notebook_node(nb)
    page_path = workdir / "quickstart.html"
    page_path.write_text(body, "utf-8")
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": 1100, "height": 900}, device_scale_factor=1)
            # offline: the export's CDN scripts (require.js, MathJax) are refused, not waited for
            page.route("**/*", lambda route: route.continue_() if route.request.url.startswith(("file:", "data:"))
                       else route.abort())
            page.goto(page_path.as_uri(), wait_until="load")
            page.wait_for_function("() => Array.from(document.images).every(i => i.complete)", timeout=20000)
            images = page.evaluate("""() => Array.from(document.images).map(i => ({
                png: i.src.startsWith('data:image/png;base64,'), length: i.src.length,
                width: i.naturalWidth, height: i.naturalHeight}))""")
            video = page.evaluate("""() => Array.from(document.querySelectorAll('video')).map(v => ({
                mp4: v.src.startsWith('data:video/mp4;base64,'), loop: v.loop}))""")
            page.screenshot(path=str(artifacts / "notebook-quickstart.png"), full_page=True)
        finally:
            browser.close()
    shown = [i for i in images if i["png"] and i["length"] > 10000 and i["width"] > 0 and i["height"] > 0]
    assert len(shown) >= 6, images           # thumbnail, picture, 3 styles, parameters, snapshot
    assert max(i["width"] for i in shown) == 512
    assert video and all(v["mp4"] and v["loop"] for v in video), video
