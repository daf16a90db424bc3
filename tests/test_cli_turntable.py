"""`toonshade turntable`: every format reads back with its frame count, fps
and loop flag; frames are the stills at the turntable's angles; bad
arguments exit 2 with one line and leave nothing behind."""
from __future__ import annotations

import io

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import toonshade
from toonshade import examples
from toonshade.cli import main
from toonshade.cli.turntable import progress_bar
from toonshade.export import frame_name

W, H = 64, 48


def turntable(tmp_path, *args):
    result = CliRunner().invoke(main, ["turntable", "--example", "spot", "--size", f"{W}x{H}", *args],
                                catch_exceptions=False)
    return result


def png_frames(directory):
    return [iio.imread(p) for p in sorted(directory.iterdir())]


@pytest.fixture(scope="module")
def stills():
    """Stills of spot at any yaw, from one renderer with the command's defaults
    (a turntable's fit camera is the bounding sphere's)."""
    renderer = toonshade.Renderer(W, H)
    mesh = examples.load("spot")

    def still(yaw, **kw):
        kw.setdefault("camera", "thesis" if kw.get("style") == "thesis" else "sphere")
        return renderer.render(mesh, yaw=yaw, **kw)
    yield still
    renderer.close()


@pytest.mark.parametrize("name", ["spin.gif", "spin.mp4", "spin.webm", "spin.apng", "spin"])
def test_each_format_reads_back_count_fps_and_loop(tmp_path, name):
    out = tmp_path / name
    result = turntable(tmp_path, "-o", str(out), "--frames", "8", "--turns", "1", "--fps", "20")
    assert result.exit_code == 0, result.output
    assert f"{out}: 8 frames, {W}x{H}, 20 fps" in result.stdout
    if name.endswith((".mp4", ".webm")):
        meta = iio.immeta(out, plugin="FFMPEG")
        assert meta["fps"] == 20
        assert meta["codec"] == ("h264" if name.endswith(".mp4") else "vp9")
        assert imageio_ffmpeg.count_frames_and_secs(str(out)) == (8, 0.4)
    elif name.endswith((".gif", ".apng")):
        with Image.open(out) as image:
            assert image.n_frames == 8
            assert image.info["loop"] == 0
            durations = []
            for k in range(8):
                image.seek(k)
                durations.append(image.info["duration"])
            assert sum(durations) == pytest.approx(400)
    else:
        assert sorted(p.name for p in out.iterdir()) == [frame_name(k) for k in range(8)]
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


def test_turns_one_frames_are_the_stills_at_2pi_k_over_n(tmp_path, stills):
    n = 12
    out = tmp_path / "frames"
    assert turntable(tmp_path, "-o", str(out), "--frames", str(n), "--turns", "1", "-q").exit_code == 0
    frames = png_frames(out)
    assert len(frames) == n
    for k in range(n):
        np.testing.assert_array_equal(frames[k][..., :3], stills(360.0 * k / n)[..., :3])
    assert not np.array_equal(frames[0], frames[-1])
    after_last = stills(360.0 * n / n)[..., :3]          # frame N: a whole turn = frame 0
    assert np.mean(np.any(after_last != frames[0][..., :3], axis=2)) < 0.002
    assert not np.array_equal(frames[-1][..., :3], after_last)


@pytest.mark.parametrize("ssaa", ["1", "2"])
def test_gif_frames_keep_the_toon_colours_exactly(tmp_path, stills, ssaa):
    out = tmp_path / "spin.gif"
    assert turntable(tmp_path, "-o", str(out), "--frames", "6", "--turns", "1", "--ssaa", ssaa,
                     "--style", "thesis", "-q").exit_code == 0
    with Image.open(out) as gif:
        for k in range(6):
            gif.seek(k)
            want = stills(360.0 * k / 6, ssaa=int(ssaa), style="thesis")[..., :3]
            np.testing.assert_array_equal(np.asarray(gif.convert("RGB")), want)


def test_speed_is_degrees_per_second(tmp_path, stills):
    out = tmp_path / "frames"
    assert turntable(tmp_path, "-o", str(out), "--frames", "31", "--fps", "30", "--speed", "40",
                     "-q").exit_code == 0
    frames = png_frames(out)
    np.testing.assert_array_equal(frames[30][..., :3], stills(40.0)[..., :3])
    np.testing.assert_array_equal(frames[15][..., :3], stills(20.0)[..., :3])


def test_start_yaw_and_other_axis(tmp_path, stills):
    out = tmp_path / "frames"
    args = ["-o", str(out), "--frames", "4", "--turns", "1", "--axis", "x", "--yaw", "90", "-q"]
    assert turntable(tmp_path, *args).exit_code == 0
    frames = png_frames(out)
    np.testing.assert_array_equal(frames[1][..., :3], stills(90.0, pitch=90.0)[..., :3])


@pytest.mark.parametrize("name", ["clear.apng", "clear.webm", "clear"])
def test_transparent_background_carries_into_the_file(tmp_path, stills, name):
    out = tmp_path / name
    assert turntable(tmp_path, "-o", str(out), "--frames", "3", "--transparent", "-q").exit_code == 0
    want = stills(0.0, transparent=True)[..., 3]
    assert want.min() == 0 and want.max() == 255
    if name.endswith(".webm"):
        reader = imageio_ffmpeg.read_frames(str(out), pix_fmt="rgba", bpp=4,
                                            input_params=["-c:v", "libvpx-vp9"])
        next(reader)
        alpha = np.frombuffer(next(reader), np.uint8).reshape(H, W, 4)[..., 3]
        assert (np.abs(alpha.astype(int) - want) < 40).mean() > 0.95
    elif name.endswith(".apng"):
        with Image.open(out) as image:
            assert image.mode == "RGBA"
            np.testing.assert_array_equal(np.asarray(image)[..., 3], want)
    else:
        np.testing.assert_array_equal(png_frames(out)[0][..., 3], want)


@pytest.mark.parametrize("args, message", [
    (["-o", "out.xyz", "--frames", "3"], "unknown animation format '.xyz'"),
    (["-o", "out.gif", "--frames", "0"], "frame count must be at least 1"),
    (["-o", "out.gif", "--fps", "-5"], "fps must be positive"),
    (["-o", "missing/out.gif", "--frames", "3"], "does not exist"),
    (["-o", "out.mp4", "--frames", "3", "--transparent"], "MP4 (H.264) cannot store transparency"),
    (["-o", "out.gif", "--frames", "3", "--seconds", "1"], "not both"),
    (["-o", "out.gif", "--frames", "3", "--fps", "60"], "GIF plays at most 50 fps"),
    (["-o", "out.gif", "--turns", "0"], "turns must not be 0"),
])
def test_bad_arguments_exit_2_with_one_line_and_no_file(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    result = turntable(tmp_path, *args)
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert lines[0].startswith("toonshade: ")
    assert list(tmp_path.iterdir()) == []


def test_unreadable_model_exits_2_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 1 2\nf 1 2 9\n")
    out = tmp_path / "out.gif"
    result = CliRunner().invoke(main, ["turntable", str(bad), "-o", str(out), "--frames", "2"])
    assert result.exit_code == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.obj"]


def test_failure_mid_way_leaves_no_half_written_file(tmp_path, monkeypatch):
    from toonshade.render import Renderer, RenderError
    real = Renderer.render
    calls = []

    def failing(self, mesh, **kwargs):
        calls.append(1)
        if len(calls) == 4:
            raise RenderError("GL context lost")
        return real(self, mesh, **kwargs)

    monkeypatch.setattr(Renderer, "render", failing)
    for name in ("spin.mp4", "spin.gif", "spin"):
        calls.clear()
        result = turntable(tmp_path, "-o", str(tmp_path / name), "--frames", "10")
        assert result.exit_code == 2 and "GL context lost" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_no_progress_bar_without_a_terminal(tmp_path):
    result = turntable(tmp_path, "-o", str(tmp_path / "a.gif"), "--frames", "3")
    assert result.exit_code == 0 and result.stderr == ""
    quiet = turntable(tmp_path, "-o", str(tmp_path / "b.gif"), "--frames", "3", "-q")
    assert quiet.exit_code == 0 and quiet.stdout == "" and quiet.stderr == ""


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_on_a_terminal_shows_count_rate_and_eta():
    stream = FakeTerminal()
    with progress_bar(3, "spin.gif", quiet=False, stream=stream) as bar:
        bar.update(1)
        bar.update(2)
    text = stream.getvalue()
    assert "spin.gif" in text and "3/3" in text and "frame/s" in text and "<" in text   # elapsed<ETA
    quiet = FakeTerminal()
    with progress_bar(3, "spin.gif", quiet=True, stream=quiet) as bar:
        bar.update(3)
    assert quiet.getvalue() == ""


def test_sample_turntable_for_people_to_look_at(artifacts):
    out = artifacts / "turntable_spot.gif"
    result = CliRunner().invoke(main, ["turntable", "--example", "spot", "--size", "160x140", "-o", str(out),
                                       "--frames", "24", "--turns", "1", "-q"])
    assert result.exit_code == 0, result.stderr
    with Image.open(out) as gif:
        assert gif.n_frames == 24 and gif.info["loop"] == 0


@pytest.mark.parametrize("target", ["spin.gif", "frames/"])
def test_sigterm_leaves_no_unfinished_file(tmp_path, target):
    """A turntable ended by SIGTERM (a scheduler's stop, `timeout`) removes its hidden
    unfinished file or folder, and exits 128 + 15."""
    import signal
    import subprocess
    import sys
    import time
    exe = [sys.executable, "-c", "from toonshade.cli import main; main()"]
    proc = subprocess.Popen(exe + ["turntable", "--example", "spot", "--size", "200x200", "--frames", "100000",
                                   "-o", str(tmp_path / target)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while not any(p.name.startswith(".") for p in tmp_path.iterdir()) and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(0.5)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 128 + signal.SIGTERM
    assert list(tmp_path.iterdir()) == []
