// Tone of a G-buffer pixel: the light term t = N.L (view space) mapped to a
// colour that multiplies the base colour.
//   TONE_MODE 0  bands: TONE_BANDS bands split at uThresholds (increasing N.L),
//                band i multiplies by uBandColors[i] (factor x shade colour);
//                band edges are anti-aliased over about one pixel (from the
//                derivative of t), or softened over uFeather pixels
//   TONE_MODE 1  ramp: a gradient map image, nearest-sampled at (t + 1) / 2
//   TONE_MODE 2  gooch: cool-to-warm, Gooch et al. 1998
//   TONE_MODE 3  flat: the base colour
//   TONE_MODE 4  none: the paper (background) colour, for ink drawings
// SPECULAR adds a hard specular band, RIM a rim light; both fade out on dark
// base colours (value below DARK_HI, gone at DARK_LO): a white highlight on a
// black patch reads as a smudge of paint, not as light. Everything is
// branch-free with constant loop counts (#defines): on a software rasteriser
// a data-dependent branch costs more than the arithmetic it skips.
// The parameters (uThresholds, uBandColors, uFeather, ..., lightDirection)
// are the table toon_pipeline.TONE: uniforms, or compile-time constants in
// the constants build (one program per parameter set): llvmpipe spends far
// more on a uniform than on a literal (measured: specular + rim cost 0.16x
// diffuse with uniforms, 0.04x with literals), as constants fold into the code.
#include "toon_tone.params.glsl"
uniform sampler2D uRamp;
// base-colour value below which highlights fade, and where they are gone
#define DARK_HI 0.40
#define DARK_LO 0.12

// 0 below edge, 1 above, a smooth step over w (w: the change of x over the
// edge's width in pixels, at least one pixel: the edge is anti-aliased)
float toon_step(float edge, float x, float w) {
    return smoothstep(edge - 0.5 * w, edge + 0.5 * w, x);
}

// the width of the step in x: uFeather pixels, at least one
float toon_width(float x) {
    return fwidth(x) * max(uFeather, 1.0);
}

// n: unit normal, l: towards the light, v: towards the eye (view space)
vec3 toon_tone(vec3 n, vec3 l, vec3 v, vec3 base, vec3 paper) {
    float t = dot(n, l);
    vec3 c;
#if TONE_MODE == 0
    float w = toon_width(t);
    vec3 f = uBandColors[0];
    for (int i = 1; i < TONE_BANDS; i++) {
        f = mix(f, uBandColors[i], toon_step(uThresholds[i - 1], t, w));
    }
    c = base * f;
#elif TONE_MODE == 1
    ivec2 size = textureSize(uRamp, 0);
    int k = clamp(int((t * 0.5 + 0.5) * float(size.x)), 0, size.x - 1);
    c = base * texelFetch(uRamp, ivec2(k, 0), 0).rgb;
#elif TONE_MODE == 2
    vec3 kc = uCool + uGoochAlpha * base;
    vec3 kw = uWarm + uGoochBeta * base;
    c = mix(kc, kw, t * 0.5 + 0.5);
#elif TONE_MODE == 3
    c = base;
#else
    c = paper;
#endif
#if defined(SPECULAR) || defined(RIM)
    float lit = smoothstep(DARK_LO, DARK_HI, max(base.r, max(base.g, base.b)));
#endif
#ifdef SPECULAR
    vec3 h = normalize(l + v);
    float s = dot(n, h);                                   // thresholded at uSpecularCos: no pow()
    c = mix(c, uSpecularColor, uSpecular * lit * toon_step(uSpecularCos, s, toon_width(s)) * step(0.0, t));
#endif
#ifdef RIM
    float r = 1.0 - max(dot(n, v), 0.0);
    float k_rim = toon_step(1.0 - uRimWidth, r, toon_width(r)) * (uRimLitOnly ? step(0.0, t) : 1.0);
    c = mix(c, uRimColor, uRim * lit * k_rim);
#endif
    return clamp(c, 0.0, 1.0);
}
