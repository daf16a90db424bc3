// Tone of a G-buffer pixel: the light term t = N.L (view space) mapped to a
// colour that multiplies the base colour.
//   TONE_MODE 0  bands: TONE_BANDS bands split at uThresholds (increasing N.L),
//                band i multiplies by uBandColors[i] (factor x shade colour);
//                with FEATHER, band edges soften over uFeather pixels
//   TONE_MODE 1  ramp: a gradient map image, nearest-sampled at (t + 1) / 2
//   TONE_MODE 2  gooch: cool-to-warm, Gooch et al. 1998
//   TONE_MODE 3  flat: the base colour
//   TONE_MODE 4  none: the paper (background) colour, for ink drawings
// SPECULAR adds a hard specular band, RIM a rim light. Everything is
// branch-free with constant loop counts (#defines): on a software rasteriser
// a data-dependent branch costs more than the arithmetic it skips.
#define MAX_BANDS 8
// The parameters (uThresholds, uBandColors, uFeather, ..., lightDirection)
// are the table toon_pipeline.TONE: uniforms, or compile-time constants in
// the constants build (one program per parameter set): llvmpipe spends far
// more on a uniform than on a literal (measured: specular + rim cost 0.16x
// diffuse with uniforms, 0.04x with literals), as constants fold into the code.
#include "toon_tone.params.glsl"
uniform sampler2D uRamp;

// 0 below edge, 1 above; with FEATHER a smooth step over w
float toon_step(float edge, float x, float w) {
#ifdef FEATHER
    return smoothstep(edge - 0.5 * w, edge + 0.5 * w, x);
#else
    return step(edge, x);
#endif
}

// n: unit normal, l: towards the light, v: towards the eye (view space)
vec3 toon_tone(vec3 n, vec3 l, vec3 v, vec3 base, vec3 paper) {
    float t = dot(n, l);
    vec3 c;
#if TONE_MODE == 0
#ifdef FEATHER
    float w = fwidth(t) * uFeather;
#else
    float w = 0.0;
#endif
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
#ifdef SPECULAR
    vec3 h = normalize(l + v);
    float s = dot(n, h);                                   // thresholded at uSpecularCos: no pow()
#ifdef FEATHER
    float ws = fwidth(s) * uFeather;
#else
    float ws = 0.0;
#endif
    c = mix(c, uSpecularColor, uSpecular * toon_step(uSpecularCos, s, ws) * step(0.0, t));
#endif
#ifdef RIM
    float r = 1.0 - max(dot(n, v), 0.0);
#ifdef FEATHER
    float wr = fwidth(r) * uFeather;
#else
    float wr = 0.0;
#endif
    float k_rim = toon_step(1.0 - uRimWidth, r, wr) * (uRimLitOnly ? step(0.0, t) : 1.0);
    c = mix(c, uRimColor, uRim * k_rim);
#endif
    return clamp(c, 0.0, 1.0);
}
