"""``Mesh._repr_html_``: a short summary table and a small ``cel`` thumbnail.

Cheap (a 160 px render on the kernel's shared Renderer) and never raises: a
thumbnail that cannot be drawn (no GL, a huge model) leaves the table alone."""
from __future__ import annotations

import html

THUMBNAIL_SIZE = (160, 160)
THUMBNAIL_MAX_TRIANGLES = 2_000_000


def _rows(mesh) -> list[tuple[str, str]]:
    rows = [("name", mesh.name or "—"), ("format", mesh.source_format or "—"),
            ("vertices", f"{mesh.vertex_count:,}"), ("triangles", f"{mesh.triangle_count:,}"),
            ("attributes", ", ".join(mesh.attributes()))]
    if mesh.materials:
        rows.append(("materials", f"{len(mesh.materials)}"))
    try:
        lo, hi = mesh.bounds() if callable(mesh.bounds) else mesh.bounds
        rows.append(("size", " × ".join(f"{v:.3g}" for v in (hi - lo))))
    except Exception:       # noqa: BLE001 - an empty or odd mesh has no bounds to show
        pass
    return rows


def thumbnail_url(mesh) -> str | None:
    """A PNG data URL of a small ``cel`` render, or None when it cannot be drawn."""
    if mesh.triangle_count == 0 or mesh.triangle_count > THUMBNAIL_MAX_TRIANGLES:
        return None
    try:
        from .core import _lock, shared_renderer
        from .media import data_url, png_bytes
        with _lock:
            img = shared_renderer().render(mesh, style="cel", size=THUMBNAIL_SIZE)
        return data_url("image/png", png_bytes(img))
    except Exception:       # noqa: BLE001 - a repr must never fail
        return None


def mesh_html(mesh) -> str:
    try:
        rows = _rows(mesh)
    except Exception:       # noqa: BLE001
        return f"<pre>{html.escape(repr(mesh))}</pre>"
    table = "".join(f'<tr><th style="text-align:left;padding-right:1em">{html.escape(k)}</th>'
                    f'<td style="text-align:left">{html.escape(v)}</td></tr>' for k, v in rows)
    table = f'<table style="margin:0">{table}</table>'
    url = thumbnail_url(mesh)
    if url is None:
        return f'<div class="toonshade-mesh"><b>toonshade.Mesh</b>{table}</div>'
    w, h = THUMBNAIL_SIZE
    return (f'<div class="toonshade-mesh" style="display:flex;gap:1em;align-items:center">'
            f'<img src="{url}" width="{w}" height="{h}" alt="cel thumbnail">'
            f'<div><b>toonshade.Mesh</b>{table}</div></div>')
