"""Tone of toonshade's own styles (issue 6): bands, feather, ramp images,
Gooch, rim and specular, hatching, paper, wobble determinism."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from toonshade import Renderer
from toonshade.styles import apply_overrides, resolve_style
from toonshade.styles.toon_pipeline import noise_image

from test_styles_lines import model_mask, sphere_mesh

BG = (255, 0, 0)


@pytest.fixture(scope="module")
def r():
    renderer = Renderer(256, 256)
    yield renderer
    renderer.close()


@pytest.fixture(scope="module")
def sphere():
    return sphere_mesh()


def tone_style(*settings: str):
    """cel with a white sphere, red background, black lines, nothing but bands."""
    return apply_overrides(resolve_style("cel"), ["color=#ffffff", "background=#ff0000", "lines.color=#000000",
                                                  "tone.rim=0", "tone.specular=0", "tone.feather=0",
                                                  "tone.shadow_color=#ffffff", *settings])


def colours(img: np.ndarray, where: np.ndarray) -> set[tuple[int, int, int]]:
    return {tuple(int(v) for v in c) for c in img[where][:, :3]}


def band_colours(img: np.ndarray, where: np.ndarray) -> set[tuple[int, int, int]]:
    """The colours of the bands themselves: those away from a band edge (band
    edges are anti-aliased, so the pixels on them are blends)."""
    rgb = img[..., :3].astype(int)
    same = np.ones(where.shape, bool)
    for axis in (0, 1):
        for shift in (1, -1):
            same &= (np.roll(rgb, shift, axis=axis) == rgb).all(axis=2)
    return colours(img, where & same)


@pytest.mark.parametrize("bands", [2, 3, 5])
def test_n_bands_give_n_colours(r, sphere, bands):
    style = tone_style(f"tone.bands={bands}", "tone.shadow_edge=-0.3", "tone.light_edge=0.6")
    img = r.render(sphere, style=style)
    mask = model_mask(img)
    inside = ndimage.binary_erosion(mask, iterations=4)       # away from the outline and its anti-aliasing
    found = band_colours(img, inside)
    expected = {tuple(int(round(255 * f)) for f in c) for c in style.tone.band_colors()}
    assert len(found) == bands, sorted(found)
    assert all(min(abs(a - b) for b in (e[0] for e in expected)) <= 1 for a in (f[0] for f in found))
    # whole picture: band colours, background, line colour and line blends over them only
    everything = colours(img, np.ones(mask.shape, bool))
    assert BG in everything and (0, 0, 0) in everything


def test_explicit_thresholds_and_factors(r, sphere):
    style = tone_style("tone.bands=3", "tone.thresholds=-0.2,0.4", "tone.factors=0.2,0.6,1.0", "lines.width=0")
    img = r.render(sphere, style=style)
    inside = ndimage.binary_erosion(model_mask(img), iterations=2)
    found = sorted(c[0] for c in band_colours(img, inside))
    assert found == [51, 153, 255]


def test_feather_softens_band_edges(r, sphere):
    hard = r.render(sphere, style=tone_style("tone.bands=3", "lines.width=0"))
    soft = r.render(sphere, style=tone_style("tone.bands=3", "lines.width=0", "tone.feather=3"))
    inside = ndimage.binary_erosion(model_mask(hard), iterations=2)
    assert len(band_colours(hard, inside)) == 3
    blended = lambda img: (inside & ~np.isin(img[..., 0], [int(round(255 * f)) for f in (0.5, 0.75, 1.0)]
                                             + sorted(c[0] for c in band_colours(hard, inside)))).sum()
    assert len(colours(soft, inside)) > 8
    assert blended(soft) > 2 * blended(hard)


def test_band_edges_are_anti_aliased_over_about_a_pixel_at_ssaa_1(r, sphere):
    img = r.render(sphere, style=tone_style("tone.bands=3", "lines.width=0"))
    inside = ndimage.binary_erosion(model_mask(img), iterations=2)
    bands = band_colours(img, inside)
    assert len(bands) == 3
    levels = np.array(sorted(c[0] for c in bands))
    value = img[..., 0].astype(int)
    between = inside & ~np.isin(value, levels)
    assert between.sum() > 50                             # the edges are blends, not stair steps
    # ... one or two pixels wide: the blends lie next to a band pixel
    near_band = ndimage.binary_dilation(inside & np.isin(value, levels), iterations=2)
    assert (between & ~near_band).sum() <= 0.02 * between.sum()


def test_shade_colours_per_band(r, sphere):
    img = r.render(sphere, style=tone_style("tone.bands=2", "tone.colors=#3344aa;#ffffff", "tone.factors=1,1",
                                            "lines.width=0"))
    inside = ndimage.binary_erosion(model_mask(img), iterations=2)
    assert band_colours(img, inside) == {(0x33, 0x44, 0xAA), (255, 255, 255)}


def test_ramp_image_is_honoured(r, sphere, tmp_path):
    from PIL import Image
    ramp = np.array([[[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]]], np.uint8)
    path = tmp_path / "ramp.png"
    Image.fromarray(np.repeat(ramp, 3, axis=0)).save(path)
    style = tone_style("tone.mode=ramp", f"tone.ramp={path}", "lines.width=0", "background=#000000")
    img = r.render(sphere, style=style)
    mask = img[..., :3].max(axis=2) > 0
    inside = ndimage.binary_erosion(mask, iterations=2)
    found = colours(img, inside)
    # nearest-sampled: only the ramp's own colours, and (with N.L over -1..1 on a sphere) most of them
    assert found <= {(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 255)}
    assert len(found) >= 3
    # the lit side (light from the upper left) takes the right end of the ramp
    h, w = mask.shape
    ys, xs = np.nonzero(inside)
    lit = img[ys[np.argmin(xs + ys)], xs[np.argmin(xs + ys)], :3]
    assert tuple(lit) in {(255, 255, 255), (0, 0, 255)}


def test_ramp_errors_name_the_key(r, sphere, tmp_path):
    from toonshade.styles import StyleError
    with pytest.raises(StyleError, match="tone.ramp"):
        r.render(sphere, style=tone_style("tone.mode=ramp"))
    with pytest.raises(StyleError, match="tone.ramp"):
        r.render(sphere, style=tone_style("tone.mode=ramp", f"tone.ramp={tmp_path / 'missing.png'}"))


def test_gooch_is_warm_towards_the_light(r, sphere):
    img = r.render(sphere, style=apply_overrides(resolve_style("gooch"), ["color=#808080", "tone.specular=0",
                                                                           "lines.width=0"])).astype(int)
    mask = img[..., :3].min(axis=2) < 250
    ys, xs = np.nonzero(ndimage.binary_erosion(mask, iterations=3))
    lit = img[ys[np.argmin(xs + ys)], xs[np.argmin(xs + ys)]]        # upper left, towards the light
    dark = img[ys[np.argmax(xs + ys)], xs[np.argmax(xs + ys)]]       # lower right
    assert lit[0] - lit[2] > 40            # warm: more red than blue
    assert dark[2] - dark[0] > 40          # cool: more blue than red


def test_rim_and_specular_add_light(r, sphere):
    base = r.render(sphere, style=tone_style("lines.width=0", "color=#808080"))
    rim = r.render(sphere, style=tone_style("lines.width=0", "color=#808080", "tone.rim=1", "tone.rim_width=0.3",
                                            "tone.rim_lit_only=false"))
    spec = r.render(sphere, style=tone_style("lines.width=0", "color=#808080", "tone.specular=1"))
    inside = ndimage.binary_erosion(model_mask(base), iterations=2)
    brighter_rim = (rim[..., 1].astype(int) > base[..., 1] + 50) & inside
    brighter_spec = (spec[..., 1].astype(int) > base[..., 1] + 50) & inside
    assert brighter_rim.sum() > 500
    dist = ndimage.distance_transform_edt(inside)
    assert np.median(dist[brighter_rim]) < 15                      # the rim hugs the outline
    assert 20 < brighter_spec.sum() < inside.sum() * 0.2            # a highlight, not the whole sphere
    assert np.median(dist[brighter_spec]) > 20                      # inside, not on the rim


def test_hatching_darkens_the_shadow_side(r, sphere):
    style = apply_overrides(resolve_style("sketch"), ["paper.grain=0", "lines.width=0"])
    img = r.render(sphere, style=style).astype(int)
    plain = r.render(sphere, style=apply_overrides(style, ["hatching.layers=0"])).astype(int)
    lum = img[..., :3].mean(axis=2)
    mask = np.abs(img - plain).sum(axis=2) > 0
    assert mask.any()
    h, w = lum.shape
    lit = lum[h // 2 - 15:h // 2 + 15, w // 5 - 10:w // 5 + 10].mean()          # the light is to the left
    shade = lum[h // 2 - 15:h // 2 + 15, w * 9 // 10 - 8:w * 9 // 10 + 8].mean()
    assert shade < lit - 12
    assert np.abs(img - plain)[: h // 2, : w // 3].sum() == 0                     # no strokes on the lit side


def test_paper_grain_covers_the_background(r, sphere):
    img = r.render(sphere, style="ink")
    corner = img[:16, :16, :3].astype(int)
    assert corner.reshape(-1, 3).std(axis=0).min() > 1.0      # grain, not a flat colour
    smooth = r.render(sphere, style=apply_overrides(resolve_style("ink"), ["paper.grain=0"]))
    assert smooth[:16, :16, :3].reshape(-1, 3).std(axis=0).max() == 0


def test_noise_is_seeded():
    assert np.array_equal(noise_image(3), noise_image(3))
    assert not np.array_equal(noise_image(3), noise_image(4))


def test_the_noise_texture_is_made_for_styles_that_sample_it_only(sphere):
    """Making the noise costs ~50 ms: a cel frame (no paper, hatching or
    image-space wobble) makes none; ink's paper grain samples it."""
    with Renderer(64, 64) as fresh:
        fresh.render(sphere, style="cel")
        pipe = fresh._pipeline(resolve_style("cel"))
        assert len(pipe._noise) == 0
        fresh.render(sphere, style="ink")
        assert len(fresh._pipeline(resolve_style("ink"))._noise) == 1


def test_wobble_is_deterministic(r, sphere):
    style = resolve_style("sketch")
    a = r.render(sphere, style=style, yaw=17)
    b = r.render(sphere, style=style, yaw=17)
    assert np.array_equal(a, b)
    with Renderer(256, 256) as other:                   # another context, same picture
        assert np.array_equal(a, other.render(sphere, style=style, yaw=17))
    c = r.render(sphere, style=apply_overrides(style, ["seed=7"]), yaw=17)
    assert not np.array_equal(a, c)
    straight = r.render(sphere, style=apply_overrides(style, ["lines.wobble=0"]), yaw=17)
    assert np.abs(a.astype(int) - straight).sum() > 0


def test_transparent_background(r, sphere):
    img = r.render(sphere, style="cel", transparent=True)
    assert img[0, 0, 3] == 0
    assert img[128, 128, 3] == 255
    alpha = img[..., 3]
    assert ((alpha > 0) & (alpha < 255)).any()          # anti-aliased outline


def test_base_colour_from_the_model(r):
    """Material colours, vertex colours and the base-colour texture reach the tone."""
    from toonshade import examples
    from toonshade.mesh.mesh import Material

    from test_styles_lines import cube_mesh
    flat = ["tone.mode=flat", "tone.rim=0", "tone.specular=0", "lines.width=0", "background=#000000"]
    spot = examples.load("spot")                               # textured
    textured = r.render(spot, style=apply_overrides(resolve_style("cel"), flat))
    fixed = r.render(spot, style=apply_overrides(resolve_style("cel"), flat + ["color=#80c040"]))
    on_model = textured[..., :3].max(axis=2) > 0
    assert len(colours(textured, on_model)) > 50               # the texture's many colours
    assert colours(fixed, fixed[..., :3].max(axis=2) > 0) == {(0x80, 0xC0, 0x40)}
    cube = cube_mesh()
    cube.colors = np.tile(np.array([1.0, 0.5, 0.0], np.float32), (len(cube.positions), 1))
    cube.materials = [Material("m", (0.5, 1.0, 1.0))]
    img = r.render(cube, style=apply_overrides(resolve_style("cel"), flat), yaw=29, pitch=23)
    found = colours(img, img[..., :3].max(axis=2) > 0)         # material x vertex colour = (0.5, 0.5, 0)
    assert found and all(max(abs(a - b) for a, b in zip(c, (128, 128, 0))) <= 1 for c in found), found


def test_object_space_hatching_turns_with_the_model(r, sphere):
    """A sphere turning about its vertical axis looks the same, so screen-space
    hatching stays put while object-space hatching turns with the sphere."""
    def pair(space):
        style = apply_overrides(resolve_style("sketch"), [f"hatching.space={space}", "paper.grain=0", "lines.width=0",
                                                          "hatching.jitter=0"])
        a, b = (r.render(sphere, style=style, yaw=y).astype(int) for y in (0.0, 20.0))
        return np.abs(a - b)[..., :3].sum(axis=2) > 60
    screen, obj = pair("screen"), pair("object")
    assert obj.sum() > 20 * max(screen.sum(), 10), (screen.sum(), obj.sum())


def test_specular_and_rim_never_paint_over_dark_base_colours(r, sphere):
    def brightest(color):
        img = r.render(sphere, style=tone_style(f"color={color}", "tone.specular=1", "tone.rim=1",
                                                "tone.specular_color=#ffffff", "tone.rim_color=#ffffff",
                                                "lines.width=0", "background=#000000"))
        inside = ndimage.binary_erosion(img[..., :3].max(axis=2) > 0, iterations=2)
        return img[inside][:, :3].max()
    assert brightest("#101010") <= 0x10 + 1                  # a dark patch keeps its colour
    assert brightest("#d0d0d0") == 255                        # a light one gets its highlight and rim
