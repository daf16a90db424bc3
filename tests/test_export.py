"""Animation writers: what is written reads back (frame count, fps, loop,
pixels, alpha), bad targets fail with one clear error and leave nothing."""
from __future__ import annotations

import resource
import weakref
from pathlib import Path

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

from toonshade import ToonshadeError
from toonshade.export import ExportError, frame_name, make_writer, open_writer, write_frames

PALETTE = np.array([(240, 240, 230), (200, 80, 60), (120, 40, 30), (20, 20, 20)], np.uint8)


def toon_frame(k: int, n: int, size=(64, 48), transparent=False) -> np.ndarray:
    """A few-colour frame: a shaded, outlined disc going round; clear background if transparent."""
    width, height = size
    yy, xx = np.mgrid[:height, :width]
    angle = 2 * np.pi * k / n
    cx, cy = width / 2 + width / 4 * np.cos(angle), height / 2 + height / 4 * np.sin(angle)
    radius = np.hypot(xx - cx, yy - cy)
    rim = min(width, height) / 5
    index = np.zeros((height, width), np.intp)
    index[radius < rim] = 1
    index[(radius < rim) & (xx > cx)] = 2
    index[(radius >= rim - 2) & (radius < rim)] = 3
    frame = np.empty((height, width, 4), np.uint8)
    frame[..., :3] = PALETTE[index]
    frame[..., 3] = np.where((index == 0) & transparent, 0, 255)
    return frame


def clip(n=12, size=(64, 48), transparent=False):
    return [toon_frame(k, n, size, transparent) for k in range(n)]


def leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if ".part" in p.name)


def ffmpeg_rgba(path: Path, decoder: str | None = None) -> tuple[dict, list[np.ndarray]]:
    params = ["-c:v", decoder] if decoder else None
    reader = imageio_ffmpeg.read_frames(str(path), pix_fmt="rgba", bpp=4, input_params=params)
    meta = next(reader)
    width, height = meta["size"]
    return meta, [np.frombuffer(b, np.uint8).reshape(height, width, 4) for b in reader]


# -- GIF -------------------------------------------------------------------------
def test_gif_frames_timing_loop_and_exact_colours(tmp_path):
    frames = clip(12)
    target = tmp_path / "spin.gif"
    assert write_frames(target, frames, fps=30) == 12
    with Image.open(target) as gif:
        assert gif.n_frames == 12
        assert gif.info["loop"] == 0
        durations = []
        for k in range(12):
            gif.seek(k)
            durations.append(gif.info["duration"])
            np.testing.assert_array_equal(np.asarray(gif.convert("RGB")), frames[k][..., :3])
    assert sum(durations) == 400                       # 12 frames at 30 fps = 0.4 s
    assert set(durations) <= {30, 40}
    assert iio.imread(target, index=None).shape == (12, 48, 64, 3)
    assert imageio_ffmpeg.count_frames_and_secs(str(target))[0] == 12   # a second decoder agrees
    assert leftovers(tmp_path) == []


def test_gif_transparency_is_binary_alpha(tmp_path):
    frames = clip(6, transparent=True)
    target = tmp_path / "clear.gif"
    write_frames(target, frames, fps=10, transparent=True)
    with Image.open(target) as gif:
        assert gif.n_frames == 6
        for k in range(6):
            gif.seek(k)
            rgba = np.asarray(gif.convert("RGBA"))
            np.testing.assert_array_equal(rgba[..., 3], frames[k][..., 3])
            opaque = frames[k][..., 3] == 255
            np.testing.assert_array_equal(rgba[opaque, :3], frames[k][opaque, :3])


def test_gif_refuses_more_than_50_fps_and_delays_beyond_16_bits(tmp_path):
    with pytest.raises(ExportError, match="50 fps"):
        make_writer(tmp_path / "fast.gif", fps=60)
    with pytest.raises(ExportError, match="too slow"):
        make_writer(tmp_path / "slow.gif", fps=0.001)
    write_frames(tmp_path / "ok.gif", clip(2), fps=0.002)          # 500 s per frame still fits
    with Image.open(tmp_path / "ok.gif") as gif:
        assert gif.info["duration"] == 500_000


def test_gif_delays_keep_in_step_at_awkward_rates(tmp_path):
    write_frames(tmp_path / "a.gif", clip(30), fps=29.97)
    with Image.open(tmp_path / "a.gif") as gif:
        elapsed = 0
        for k in range(30):
            gif.seek(k)
            elapsed += gif.info["duration"]
            assert abs(elapsed - 1000 * (k + 1) / 29.97) <= 5


# -- MP4 / WebM ------------------------------------------------------------------
def test_mp4_is_h264_yuv420p_with_count_and_fps(tmp_path):
    frames = clip(15, size=(64, 48))
    target = tmp_path / "spin.mp4"
    write_frames(target, frames, fps=25)
    meta = iio.immeta(target, plugin="FFMPEG")
    assert meta["codec"] == "h264"
    assert meta["pix_fmt"].startswith("yuv420p")
    assert meta["fps"] == 25
    assert imageio_ffmpeg.count_frames_and_secs(str(target)) == (15, 0.6)
    _, decoded = ffmpeg_rgba(target)
    for got, want in zip(decoded, frames):
        assert np.abs(got[..., :3].astype(int) - want[..., :3]).mean() < 6   # lossy, but the same picture
    assert leftovers(tmp_path) == []


def test_mp4_pads_odd_sizes_to_even(tmp_path):
    target = tmp_path / "odd.mp4"
    write_frames(target, clip(3, size=(33, 21)), fps=30)
    assert iio.immeta(target, plugin="FFMPEG")["size"] == (34, 22)


def test_mp4_refuses_transparency_and_writes_nothing(tmp_path):
    with pytest.raises(ExportError, match="MP4.*transparen"):
        make_writer(tmp_path / "clear.mp4", fps=30, transparent=True)
    assert list(tmp_path.iterdir()) == []


def test_webm_vp9_opaque(tmp_path):
    target = tmp_path / "spin.webm"
    write_frames(target, clip(10), fps=20)
    meta = iio.immeta(target, plugin="FFMPEG")
    assert meta["codec"] == "vp9" and meta["fps"] == 20
    assert imageio_ffmpeg.count_frames_and_secs(str(target))[0] == 10


def test_webm_keeps_alpha(tmp_path):
    frames = clip(8, transparent=True)
    target = tmp_path / "clear.webm"
    write_frames(target, frames, fps=30, transparent=True)
    meta, decoded = ffmpeg_rgba(target, decoder="libvpx-vp9")   # ffmpeg's own vp9 decoder drops alpha
    assert meta["pix_fmt"].startswith("yuva420p")
    assert len(decoded) == 8
    for got, want in zip(decoded, frames):
        clear = want[..., 3] == 0
        inner = np.zeros_like(clear)
        inner[4:-4, 4:-4] = True                 # away from chroma-subsampled edges
        assert (got[clear & inner, 3] < 16).mean() > 0.98
        assert (got[~clear & inner, 3] > 240).mean() > 0.9


# -- APNG / PNG directory -----------------------------------------------------------
@pytest.mark.parametrize("transparent", [False, True])
def test_apng_frames_delay_loop_and_pixels(tmp_path, transparent):
    frames = clip(9, transparent=transparent)
    target = tmp_path / "spin.apng"
    write_frames(target, frames, fps=24, transparent=transparent)
    with Image.open(target) as png:
        assert png.n_frames == 9
        assert png.info["loop"] == 0
        for k in range(9):
            png.seek(k)
            assert png.info["duration"] == pytest.approx(1000 / 24)
            want = frames[k] if transparent else frames[k][..., :3]
            np.testing.assert_array_equal(np.asarray(png.convert(png.mode)), want)
        assert png.mode == ("RGBA" if transparent else "RGB")


def test_png_directory_numbered_frames_with_alpha(tmp_path):
    frames = clip(5, transparent=True)
    target = tmp_path / "frames"
    write_frames(target, frames, fps=30, transparent=True)
    assert sorted(p.name for p in target.iterdir()) == [frame_name(k) for k in range(5)]
    for k in range(5):
        np.testing.assert_array_equal(iio.imread(target / frame_name(k)), frames[k])
    assert leftovers(tmp_path) == []


def test_png_directory_into_existing_empty_dir_but_not_a_full_one(tmp_path):
    (tmp_path / "empty").mkdir()
    write_frames(tmp_path / "empty", clip(2), fps=30)
    assert len(list((tmp_path / "empty").iterdir())) == 2
    with pytest.raises(ExportError, match="not empty"):
        make_writer(tmp_path / "empty", fps=30)


# -- bad targets and failures leave nothing behind --------------------------------------
@pytest.mark.parametrize("name, message", [
    ("out.xyz", "unknown animation format '.xyz'"),
    ("out.png", "use .apng"),
    ("missing/out.gif", "does not exist"),
])
def test_bad_targets(tmp_path, name, message):
    with pytest.raises(ExportError, match=message):
        make_writer(tmp_path / name, fps=30)
    assert list(tmp_path.iterdir()) == []


def test_parent_is_a_file(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(ExportError, match="not a directory"):
        make_writer(tmp_path / "file" / "out.gif", fps=30)


@pytest.mark.parametrize("fps", [0, -5, float("nan"), float("inf"), "fast"])
def test_bad_fps(tmp_path, fps):
    with pytest.raises(ExportError, match="fps"):
        make_writer(tmp_path / "out.apng", fps=fps)


def test_export_error_is_a_toonshade_error():
    assert issubclass(ExportError, ToonshadeError)


@pytest.mark.parametrize("name", ["a.gif", "a.mp4", "a.webm", "a.apng", "adir"])
def test_error_mid_way_removes_the_partial_file_and_keeps_the_old_one(tmp_path, name):
    target = tmp_path / name
    if "." in name:
        target.write_bytes(b"previous version")
    with pytest.raises(RuntimeError):
        with open_writer(target, fps=30) as writer:
            for frame in clip(3):
                writer.write(frame)
            raise RuntimeError("renderer failed")
    assert leftovers(tmp_path) == []
    if "." in name:
        assert target.read_bytes() == b"previous version"
    else:
        assert not target.exists()


def test_frame_size_change_and_bad_frames(tmp_path):
    with pytest.raises(ExportError, match="frame 1 is 32x32"):
        write_frames(tmp_path / "a.gif", [toon_frame(0, 2), toon_frame(1, 2, size=(32, 32))])
    with pytest.raises(ExportError, match="uint8"):
        write_frames(tmp_path / "b.gif", [np.zeros((8, 8, 4), np.float32)])
    with pytest.raises(ExportError, match="shape"):
        write_frames(tmp_path / "c.gif", [np.zeros((8, 8), np.uint8)])
    with pytest.raises(ExportError, match="no frames"):
        write_frames(tmp_path / "d.gif", [])
    assert list(tmp_path.iterdir()) == []


def test_background_encoding_writes_the_same_file(tmp_path):
    frames = clip(10)
    write_frames(tmp_path / "fg.gif", frames, fps=30)
    write_frames(tmp_path / "bg.gif", frames, fps=30, background=True, queue_size=2)
    assert (tmp_path / "fg.gif").read_bytes() == (tmp_path / "bg.gif").read_bytes()


def test_background_encoding_reports_errors_and_cleans_up(tmp_path):
    with pytest.raises(ExportError, match="frame 1 is 32x32"):
        write_frames(tmp_path / "a.apng", [toon_frame(0, 2), toon_frame(1, 2, size=(32, 32))],
                     background=True)
    assert list(tmp_path.iterdir()) == []


# -- memory stays flat ------------------------------------------------------------------
def rss_bytes() -> int:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * resource.getpagesize()


@pytest.mark.parametrize("name", ["spin.gif", "spin.apng"])
def test_600_frames_at_256_are_not_held_in_memory(tmp_path, name):
    """Frames are encoded as they come: neither the frames nor their encoded
    images accumulate (600 RGBA frames at 256x256 would be 157 MB)."""
    alive: list[weakref.ref] = []
    base = [toon_frame(k, 60, size=(256, 256)) for k in range(60)]

    def frames():
        for k in range(600):
            frame = base[k % 60].copy()
            frame[k % 256, :, :3] = 0            # every frame differs
            alive.append(weakref.ref(frame))
            yield frame

    most_alive = 0
    with open_writer(tmp_path / name, fps=30) as writer:
        for k, frame in enumerate(frames()):
            writer.write(frame)
            del frame
            most_alive = max(most_alive, sum(ref() is not None for ref in alive))
            if k == 50:
                rss_at_50 = rss_bytes()
        growth = rss_bytes() - rss_at_50
    assert most_alive <= 2
    assert growth < 25 * 2**20, f"memory grew by {growth / 2**20:.0f} MiB over 550 frames"
    with Image.open(tmp_path / name) as image:
        assert image.n_frames == 600


def test_background_auto_threads_only_in_process_encoders(tmp_path):
    from toonshade.export import BackgroundWriter
    for name, threaded in (("a.gif", True), ("a.apng", True), ("frames", True),
                           ("a.mp4", False), ("a.webm", False)):
        writer = make_writer(tmp_path / name, fps=30, background="auto")
        assert isinstance(writer, BackgroundWriter) is threaded, name
        writer.abort()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["a.gif", "a.mp4", "a.apng", "frames"])
def test_written_files_get_the_usual_permissions_not_the_temp_files(tmp_path, name):
    import os
    old = os.umask(0o022)
    try:
        write_frames(tmp_path / name, clip(2), fps=30)
    finally:
        os.umask(old)
    mode = (tmp_path / name).stat().st_mode & 0o777
    assert mode == (0o755 if name == "frames" else 0o644)


def test_mp4_starts_with_its_index_for_streaming(tmp_path):
    write_frames(tmp_path / "a.mp4", clip(4), fps=30)
    data = (tmp_path / "a.mp4").read_bytes()
    assert data.index(b"moov") < data.index(b"mdat")        # +faststart: browsers play it as it loads


@pytest.mark.parametrize("script, message", [
    ("echo 'Unknown encoder libx264' >&2; exit 1", "ffmpeg stopped (exit 1): Unknown encoder libx264"),
    ("cat > /dev/null; echo 'Conversion failed!' >&2; exit 3", "ffmpeg failed (exit 3): Conversion failed!"),
])
def test_ffmpeg_failures_are_one_clear_error_and_leave_nothing(tmp_path, monkeypatch, script, message):
    import toonshade.export.video as video
    fake = tmp_path / "fake-ffmpeg"
    fake.write_text(f"#!/bin/sh\n{script}\n")
    fake.chmod(0o755)
    monkeypatch.setattr(video, "ffmpeg_exe", lambda: str(fake))
    out = tmp_path / "out"
    out.mkdir()
    big = [toon_frame(k, 40, size=(256, 256)) for k in range(40)]    # more than a pipe buffer holds
    with pytest.raises(ExportError) as caught:
        write_frames(out / "a.mp4", big, fps=30)
    assert str(caught.value) == f"{out / 'a.mp4'}: {message}"
    assert list(out.iterdir()) == []


def test_gif_keeps_up_to_256_colours_exactly_and_approximates_more(tmp_path):
    rng = np.random.default_rng(4)
    colours = rng.integers(0, 256, (256, 3), dtype=np.uint8)
    few = colours[rng.integers(0, 256, (40, 40))]                 # 256 distinct colours
    many = rng.integers(0, 256, (40, 40, 3), dtype=np.uint8)       # ~1600 colours
    write_frames(tmp_path / "a.gif", [few, many], fps=10)
    with Image.open(tmp_path / "a.gif") as gif:
        np.testing.assert_array_equal(np.asarray(gif.convert("RGB")), few)
        gif.seek(1)
        error = np.abs(np.asarray(gif.convert("RGB")).astype(int) - many)
        assert error.mean() < 20 and error.max() < 96         # uniform noise: the worst case
