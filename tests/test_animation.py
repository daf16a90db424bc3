"""Renderer.frames / toonshade.animation.frames: which angle each frame shows
(the thesis's 1 rad/s Animate, seamless turns), checked arguments, laziness,
and, with the real engine, frames equal to stills rendered at those angles."""
from __future__ import annotations

import math

import numpy as np
import pytest

import toonshade
from toonshade.animation import DEFAULT_SPEED, AnimationError, angles, frame_count, frames


class FakeRenderer:
    """Records each render() call; returns a frame that encodes its call number."""

    def __init__(self):
        self.calls: list[dict] = []

    def render(self, mesh, **kwargs):
        self.calls.append(dict(kwargs))
        frame = np.zeros((4, 4, 4), np.uint8)
        frame[...] = len(self.calls) % 256
        return frame


MESH = object()


def test_speed_in_degrees_per_second_and_the_thesis_default():
    fake = FakeRenderer()
    out = list(frames(fake, MESH, seconds=2, fps=30, speed=45))
    assert len(out) == 60
    assert fake.calls[30]["yaw"] == 45.0                     # frame 30 at 30 fps: 45 degrees
    assert [c["yaw"] for c in fake.calls[:3]] == [0.0, 1.5, 3.0]
    assert DEFAULT_SPEED == pytest.approx(math.degrees(1.0))  # the thesis's Animate: 1 rad/s


def test_without_a_speed_every_length_loops_one_turn():
    for kwargs in (dict(count=12), dict(seconds=0.4, fps=30), dict(), dict(turns=2, count=8)):
        fake = FakeRenderer()
        n = len(list(frames(fake, MESH, **kwargs)))
        turns = kwargs.get("turns", 1)
        assert fake.calls[1]["yaw"] == pytest.approx(360.0 * turns / n), kwargs
        assert fake.calls[0]["camera"] == "sphere"           # the turntable's framing: the scale stays put


def test_speed_scales_the_angle_not_the_count():
    fake = FakeRenderer()
    list(frames(fake, MESH, count=11, fps=10, speed=-25))
    assert len(fake.calls) == 11
    assert fake.calls[10]["yaw"] == pytest.approx(-25.0)


def test_turns_are_spread_so_the_loop_is_seamless():
    fake = FakeRenderer()
    list(frames(fake, MESH, count=48, turns=1))
    yaws = [c["yaw"] for c in fake.calls]
    assert yaws == [360.0 * k / 48 for k in range(48)]
    assert yaws[-1] < 360.0                                   # frame N (not drawn) would be frame 0
    assert 360.0 - yaws[-1] == pytest.approx(yaws[1])


def test_turns_alone_take_as_long_as_they_take_at_speed():
    # one turn at the thesis's 1 rad/s, 30 fps: 2π s, 188 frames; two turns at twice that: the same
    assert frame_count(fps=30, turns=1) == round(60 * math.pi) == 188
    assert frame_count(fps=30, turns=2, speed=2 * DEFAULT_SPEED) == 188
    assert frame_count(fps=30, turns=1, speed=90) == 120       # a turn at 90 degrees a second: 4 s
    assert frame_count(fps=30) == 188                          # default: one seamless turn
    assert frame_count(fps=30, seconds=1.5) == 45
    assert frame_count(fps=30, count=7, turns=3) == 7


def test_several_turns_and_backwards():
    got = angles(count=8, turns=2, speed=-1)
    np.testing.assert_allclose(got, -720.0 * np.arange(8) / 8)


@pytest.mark.parametrize("axis, key", [("y", "yaw"), ("x", "pitch"), ("Z", "roll")])
def test_axis_picks_the_angle_and_start_offset_is_kept(axis, key):
    fake = FakeRenderer()
    list(frames(fake, MESH, count=4, turns=1, axis=axis, style="thesis",
                **{key: 0.25}, light=(1, 2, 3)))
    assert [c[key] for c in fake.calls] == [0.25 + 90.0 * k for k in range(4)]
    assert all(c["style"] == "thesis" and c["light"] == (1, 2, 3) for c in fake.calls)


def test_frames_are_rendered_lazily_one_at_a_time():
    fake = FakeRenderer()
    gen = frames(fake, MESH, count=1000, turns=1)
    assert fake.calls == []
    first = next(gen)
    assert len(fake.calls) == 1 and first[0, 0, 0] == 1
    next(gen)
    assert len(fake.calls) == 2


@pytest.mark.parametrize("kwargs, message", [
    (dict(count=0), "at least 1"),
    (dict(count=-3), "at least 1"),
    (dict(count=2.5), "whole number"),
    (dict(count=5, seconds=1), "not both"),
    (dict(seconds=0.01, fps=30), "less than one frame"),
    (dict(fps=0), "fps must be positive"),
    (dict(fps=-30), "fps must be positive"),
    (dict(fps=float("nan")), "fps must be finite"),
    (dict(turns=0), "turns must not be 0"),
    (dict(turns=1, speed=0), "speed must not be 0"),
    (dict(axis="w"), "axis must be one of"),
    (dict(speed="fast", count=3), "speed must be a number"),
])
def test_bad_arguments_fail_before_any_rendering(kwargs, message):
    fake = FakeRenderer()
    with pytest.raises(AnimationError, match=message):
        frames(fake, MESH, **kwargs)                           # no next(): checked eagerly
    assert fake.calls == []
    assert issubclass(AnimationError, toonshade.ToonshadeError)


# -- with the real engine -------------------------------------------------------------
SIZE = 96


@pytest.fixture(scope="module")
def engine():
    if not hasattr(toonshade, "Renderer"):
        pytest.skip("toonshade.Renderer (the engine, issue 3) is not in this checkout")
    from toonshade import examples
    return toonshade.Renderer(width=SIZE, height=SIZE), examples.load("spot")


def test_renderer_frames_turns_equal_stills(engine):
    renderer, mesh = engine
    n = 12
    out = list(renderer.frames(mesh, count=n, turns=1))
    assert len(out) == n
    for k in (0, 1, 5, n - 1):
        still = renderer.render(mesh, yaw=360.0 * k / n, camera="sphere")
        # the same frame; a program with its parameters compiled in may round a
        # folded constant 1/255 differently on a pixel or two (llvmpipe)
        diff = np.abs(out[k].astype(int) - still)
        assert diff.max() <= 1 and (diff > 0).mean() < 0.001
    assert not np.array_equal(out[0], out[-1])
    # frame N would be frame 0 again: the model has turned exactly once
    full_turn = renderer.render(mesh, yaw=360.0, camera="sphere")
    assert np.mean(np.any(full_turn != out[0], axis=2)) < 0.002


def test_renderer_frames_thesis_animate_speed(engine):
    renderer, mesh = engine
    out = list(renderer.frames(mesh, fps=30, count=31, speed=DEFAULT_SPEED))
    np.testing.assert_array_equal(out[30], renderer.render(mesh, yaw=DEFAULT_SPEED, camera="sphere"))
    assert not np.array_equal(out[0], out[30])


def test_renderer_frames_other_axes_turn_the_model(engine):
    renderer, mesh = engine
    for axis, key in (("x", "pitch"), ("z", "roll")):
        out = list(renderer.frames(mesh, count=4, turns=1, axis=axis))
        np.testing.assert_array_equal(out[1], renderer.render(mesh, camera="sphere", **{key: 90.0}))
        assert not np.array_equal(out[0], out[1])


def test_600_frames_at_256_stream_through_without_piling_up(tmp_path):
    """The whole path (render -> background encoder -> GIF) holds a bounded
    number of frames: 600 RGBA frames at 256x256 would be 157 MB."""
    import resource
    import weakref

    from toonshade import examples
    from toonshade.export import open_writer
    from PIL import Image

    if not hasattr(toonshade, "Renderer"):
        pytest.skip("toonshade.Renderer (the engine, issue 3) is not in this checkout")

    def rss():
        with open("/proc/self/statm") as statm:
            return int(statm.read().split()[1]) * resource.getpagesize()

    mesh = examples.load("spot")
    alive: list[weakref.ref] = []
    most_alive = 0
    with toonshade.Renderer(256, 256) as renderer, \
            open_writer(tmp_path / "spin.gif", fps=30, background=True, queue_size=4) as writer:
        for k, frame in enumerate(renderer.frames(mesh, count=600, turns=2)):
            alive.append(weakref.ref(frame))
            writer.write(frame)
            del frame
            most_alive = max(most_alive, sum(ref() is not None for ref in alive))
            if k == 50:
                rss_at_50 = rss()
        growth = rss() - rss_at_50
    assert most_alive <= 2                      # the encoder thread works on its own copies
    assert growth < 25 * 2**20, f"memory grew by {growth / 2**20:.0f} MiB over 550 frames"
    with Image.open(tmp_path / "spin.gif") as gif:
        assert gif.n_frames == 600
