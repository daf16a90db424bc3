"""`toonshade gallery -o DIR` (issue 6): every preset on every shipped example, and a contact sheet."""
from __future__ import annotations

import numpy as np
from click.testing import CliRunner

from toonshade import examples
from toonshade.cli import main
from toonshade.image import load_png
from toonshade.styles import STYLES


def test_gallery_writes_images_and_contact_sheet(tmp_path):
    result = CliRunner().invoke(main, ["gallery", "-o", str(tmp_path), "--size", "64", "--ssaa", "1"])
    assert result.exit_code == 0, result.output
    sheet_path = tmp_path / "gallery.png"
    assert result.output.strip() == str(sheet_path)
    for style in STYLES:
        for model in examples.names():
            img = load_png(tmp_path / f"{style}_{model}.png")
            assert img.shape == (64, 64, 4)
            assert len(np.unique(img.reshape(-1, 4), axis=0)) >= 3      # a picture, not a blank
    sheet = load_png(sheet_path)
    assert sheet.shape[0] == 64 * len(STYLES)
    assert sheet.shape[1] > 64 * len(examples.names())


def test_gallery_subset_and_unknown_style(tmp_path):
    ok = CliRunner().invoke(main, ["gallery", "-o", str(tmp_path), "--size", "64", "--ssaa", "1", "--styles", "cel,ink"])
    assert ok.exit_code == 0, ok.output
    assert load_png(tmp_path / "gallery.png").shape[0] == 128
    assert not (tmp_path / "sketch_spot.png").exists()
    bad = CliRunner().invoke(main, ["gallery", "-o", str(tmp_path), "--styles", "cel,nope"])
    assert bad.exit_code == 2 and "nope" in bad.output
