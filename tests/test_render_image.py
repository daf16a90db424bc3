"""image.py: supersampling filter, PNG writing."""
import numpy as np
import pytest

from toonshade.image import ImageError, difference, downsample, load_png, save_png


def test_downsample_box_filter_premultiplied():
    img = np.zeros((4, 4, 4), np.uint8)
    img[:2, :2] = [255, 0, 0, 255]            # top-left block opaque red
    img[:2, 2:] = [0, 255, 0, 0]              # top-right: transparent (its green must not leak)
    img[2:, :] = [0, 0, 255, 255]
    img[3, 3] = [255, 255, 255, 255]
    out = downsample(img, 2)
    assert out.shape == (2, 2, 4)
    assert out[0, 0].tolist() == [255, 0, 0, 255]
    assert out[0, 1, 3] == 0
    assert out[1, 1].tolist() == [64, 64, 255, 255]
    mixed = img.copy()
    mixed[0, 1] = [0, 255, 0, 0]              # one of four transparent: colour stays red, alpha 3/4
    assert downsample(mixed, 2)[0, 0].tolist() == [255, 0, 0, 191]


def test_downsample_in_strips_equals_whole():
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (60, 42, 4), dtype=np.uint8)
    assert np.array_equal(downsample(img, 3, rows_per_strip=4), downsample(img, 3, rows_per_strip=1000))


def test_save_png_errors_name_the_file(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ImageError, match="file"):
        save_png(np.zeros((2, 2, 4), np.uint8), blocker / "x.png")
    with pytest.raises(TypeError):
        save_png(np.zeros((2, 2, 4), np.float32), tmp_path / "y.png")


def test_difference(tmp_path):
    a = np.zeros((2, 2, 4), np.uint8)
    b = a.copy()
    b[0, 0, 1] = 9
    assert difference(a, b, 8) == 0.25 and difference(a, b, 9) == 0.0
    assert difference(a, np.zeros((3, 2, 4), np.uint8)) == 1.0
    assert np.array_equal(load_png(save_png(b, tmp_path / "b.png")), b)


def _toon_like(h=96, w=80):
    """Flat colour blocks (a toon frame) and a smooth ramp (diffuse shading), as RGBA."""
    flat = np.zeros((h, w, 4), np.uint8)
    flat[..., 3] = 255
    flat[h // 3:, :w // 2, :3] = (200, 120, 40)
    flat[:, w // 2:, :3] = (30, 60, 220)
    ramp = np.zeros((h, w, 4), np.uint8)
    ramp[..., :3] = (np.arange(h)[:, None, None] * 2 + np.arange(w)[None, :, None] // 3).astype(np.uint8)
    ramp[..., 3] = 255
    return flat, ramp


def test_save_png_level_and_filter(tmp_path):
    """The one writer: every level and filter give the same pixels; "auto" is the shorter of
    "none" and "up" (a ramp as differences, flat colour raw); a level out of range is refused."""
    from toonshade.image import PNG_LEVEL, png_bytes
    flat, ramp = _toon_like()
    for img in (flat, ramp, flat[..., :3], flat[..., 0]):
        for level in (0, PNG_LEVEL, 9):
            for flt in ("auto", "none", "sub", "up"):
                back = load_png(save_png(img, tmp_path / "x.png", level, flt))
                want = img if img.ndim == 3 and img.shape[2] == 4 else None
                if want is not None:
                    assert np.array_equal(back, want), (level, flt)
    assert png_bytes(ramp) == png_bytes(ramp, PNG_LEVEL, "up") != png_bytes(ramp, PNG_LEVEL, "none")
    assert png_bytes(flat) == min(png_bytes(flat, PNG_LEVEL, "up"), png_bytes(flat, PNG_LEVEL, "none"), key=len)
    for bad in (-1, 10, 1.5, True):
        with pytest.raises(ValueError, match="level"):
            png_bytes(flat, bad)
    with pytest.raises(ValueError, match="filter"):
        png_bytes(flat, 1, "paeth")
    deep = (np.arange(64, dtype=np.uint16) * 1000).reshape(8, 8)
    from PIL import Image
    with Image.open(save_png(deep, tmp_path / "d.png")) as im:
        assert np.array_equal(np.asarray(im).reshape(8, 8), deep)


def _idat(data: bytes) -> bytes:
    from toonshade.export.apng import png_chunks
    return b"".join(d for k, d in png_chunks(data) if k in (b"IDAT", b"fdAT"))


def test_every_front_end_writes_the_one_png(tmp_path):
    """The CLI's PNG, turntable frame folders and APNG frames, the batch's images, a notebook
    Image and the studio's PNG frames are the bytes of image.png_bytes for their pixels (no
    second, slower writer anywhere); --png-level reaches the file."""
    from click.testing import CliRunner
    from toonshade.cli import main
    from toonshade.image import png_bytes
    run = CliRunner().invoke
    res = run(main, ["render", "--example", "spot", "--size", "96x80", "-o", str(tmp_path / "r.png")])
    assert res.exit_code == 0, res.output
    data = (tmp_path / "r.png").read_bytes()
    assert data == png_bytes(load_png(tmp_path / "r.png"))
    res = run(main, ["render", "--example", "spot", "--size", "96x80", "--png-level", "9", "-o",
                     str(tmp_path / "r9.png")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "r9.png").read_bytes() == png_bytes(load_png(tmp_path / "r.png"), 9)
    res = run(main, ["turntable", "--example", "spot", "--size", "48x40", "--frames", "2", "-o", str(tmp_path / "f")])
    assert res.exit_code == 0, res.output
    frame = (tmp_path / "f" / "frame_00001.png").read_bytes()
    from PIL import Image
    with Image.open(tmp_path / "f" / "frame_00001.png") as im:
        assert im.mode == "RGB" and frame == png_bytes(np.asarray(im))
    res = run(main, ["turntable", "--example", "spot", "--size", "48x40", "--frames", "2", "-o", str(tmp_path / "a.apng")])
    assert res.exit_code == 0, res.output
    with Image.open(tmp_path / "a.apng") as im:
        first = np.asarray(im.convert("RGB"))
    assert _idat(png_bytes(first)) in (tmp_path / "a.apng").read_bytes()
    res = run(main, ["render", "--example", "spot", "-o", str(tmp_path / "x.svg"), "--png-level", "3"])
    assert res.exit_code == 2 and "--png-level" in res.output

    from toonshade.notebook.media import Image as NotebookImage
    from toonshade.studio.render_child import encode
    flat, ramp = _toon_like()
    assert NotebookImage(ramp)._repr_png_() == png_bytes(ramp) == encode(ramp, "png")


def test_batch_writes_the_one_png(tmp_path):
    """The batch's images are the one writer's bytes, at its --png-level."""
    from click.testing import CliRunner
    from toonshade.cli import main
    from toonshade.image import png_bytes
    from conftest import shared_path
    import shutil
    src = tmp_path / "in"
    src.mkdir()
    shutil.copy(shared_path("models", "classic", "spot.obj"), src / "spot.obj")
    for level in (None, 6):
        out = tmp_path / f"out{level}"
        args = ["batch", str(src), "-o", str(out), "--styles", "diffuse", "--views", "1", "--size", "64x48",
                "--workers", "1"] + (["--png-level", str(level)] if level is not None else [])
        res = CliRunner().invoke(main, args)
        assert res.exit_code == 0, res.output
        (png,) = sorted(out.rglob("*.png"))
        assert png.read_bytes() == png_bytes(load_png(png), level)
