"""`toonshade gallery -o DIR`: every preset on the shipped example models, and a contact sheet."""
from __future__ import annotations

from pathlib import Path

import click
import numpy as np

#: the view of each example in the gallery: (yaw, pitch) in degrees
VIEWS = {"spot": (-35.0, 12.0), "teapot": (-30.0, 18.0), "torus_knot": (20.0, 25.0)}
LABEL_WIDTH = 176


def contact_sheet(cells: dict[str, list[np.ndarray]], descriptions: dict[str, str], cell: int):
    """Rows of images (preset -> images) with the preset's name to the left, as a PIL image."""
    from PIL import Image, ImageDraw, ImageFont
    rows = list(cells)
    cols = max(len(v) for v in cells.values())
    sheet = Image.new("RGB", (LABEL_WIDTH + cols * cell, len(rows) * cell), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    try:
        big, small = ImageFont.load_default(size=22), ImageFont.load_default(size=12)
    except TypeError:                       # Pillow < 10.1: one bitmap size
        big = small = ImageFont.load_default()
    for r, name in enumerate(rows):
        y = r * cell
        for c, img in enumerate(cells[name]):
            tile = Image.fromarray(img, "RGBA")
            bg = Image.new("RGBA", tile.size, (255, 255, 255, 255))
            sheet.paste(Image.alpha_composite(bg, tile).convert("RGB"), (LABEL_WIDTH + c * cell, y))
        draw.text((12, y + cell // 2 - 30), name, fill=(20, 20, 28), font=big)
        words, line, lines = descriptions.get(name, "").split(), "", []
        for w in words:                      # wrap the description to the label column
            if len(line) + len(w) + 1 > 22:
                lines.append(line)
                line = w
            else:
                line = f"{line} {w}".strip()
        if line:
            lines.append(line)
        for k, text in enumerate(lines[:6]):
            draw.text((12, y + cell // 2 + k * 15), text, fill=(90, 90, 100), font=small)
        if r:
            draw.line([(0, y), (sheet.width, y)], fill=(225, 225, 230))
    return sheet


@click.command("gallery")
@click.option("--output", "-o", "out_dir", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Folder for the images and the contact sheet gallery.png.")
@click.option("--size", "cell", type=click.IntRange(64, 2048), default=320, show_default=True,
              help="Pixels of each (square) image.")
@click.option("--styles", "style_names", default=None, metavar="A,B,...",
              help="Presets to show, comma-separated. [default: every preset]")
@click.option("--ssaa", type=click.IntRange(1, 4), default=2, show_default=True, help="Supersampling factor.")
def command(out_dir, cell, style_names, ssaa):
    """Render every style preset on the shipped example models; write each
    image and a contact sheet (DIR/gallery.png); prints the sheet's path."""
    from .. import examples
    from ..image import save_png
    from ..render import Renderer
    from ..styles import STYLES, resolve_style
    names = [n.strip() for n in style_names.split(",") if n.strip()] if style_names else list(STYLES)
    styles = {n: resolve_style(n) for n in names}
    meshes = {m: examples.load(m) for m in examples.names()}
    cells: dict[str, list[np.ndarray]] = {}
    with Renderer(cell, cell) as r:
        for name, style in styles.items():
            cells[name] = []
            for m, mesh in meshes.items():
                yaw, pitch = VIEWS.get(m, (-30.0, 15.0))
                img = r.render(mesh, style=style, yaw=yaw, pitch=pitch,
                               camera="fit", ssaa=ssaa)
                save_png(img, out_dir / f"{name}_{m}.png")
                cells[name].append(img)
    sheet = contact_sheet(cells, {n: s.description for n, s in styles.items()}, cell)
    click.echo(str(save_png(np.asarray(sheet), out_dir / "gallery.png")))
