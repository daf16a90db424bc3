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
