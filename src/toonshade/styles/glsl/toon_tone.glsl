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
// With TONE_CONSTANTS the parameters are compile-time constants (K_*
// #defines, one program per parameter set): llvmpipe spends far more on a
// uniform than on a literal (measured: specular + rim cost 0.16x diffuse
// with uniforms, 0.04x with literals), as constants fold into the code.
#ifdef TONE_CONSTANTS
const float T_THRESHOLDS[MAX_BANDS - 1] = float[MAX_BANDS - 1](K_THRESHOLDS);
const vec3 T_BAND_COLORS[MAX_BANDS] = vec3[MAX_BANDS](K_BAND_COLORS);
#define T_FEATHER K_FEATHER
#define T_WARM K_WARM
#define T_COOL K_COOL
#define T_GOOCH_ALPHA K_GOOCH_ALPHA
#define T_GOOCH_BETA K_GOOCH_BETA
#define T_SPECULAR_COLOR K_SPECULAR_COLOR
#define T_SPECULAR K_SPECULAR
#define T_SPECULAR_COS K_SPECULAR_COS
#define T_RIM_COLOR K_RIM_COLOR
#define T_RIM K_RIM
#define T_RIM_WIDTH K_RIM_WIDTH
#define T_RIM_LIT_ONLY K_RIM_LIT_ONLY
#else
uniform float uThresholds[MAX_BANDS - 1];
uniform vec3 uBandColors[MAX_BANDS];
uniform float uFeather;            // target pixels
uniform vec3 uWarm;                // k_warm = warm + beta * base
uniform vec3 uCool;                // k_cool = cool + alpha * base
uniform float uGoochAlpha;
uniform float uGoochBeta;
uniform vec3 uSpecularColor;
uniform float uSpecular;           // strength 0..1
uniform float uSpecularCos;        // N.H above which (N.H)^shininess > specular_size
uniform vec3 uRimColor;
uniform float uRim;                // strength 0..1
uniform float uRimWidth;           // band width in 1 - N.V
uniform bool uRimLitOnly;
#define T_THRESHOLDS uThresholds
#define T_BAND_COLORS uBandColors
#define T_FEATHER uFeather
#define T_WARM uWarm
#define T_COOL uCool
#define T_GOOCH_ALPHA uGoochAlpha
#define T_GOOCH_BETA uGoochBeta
#define T_SPECULAR_COLOR uSpecularColor
#define T_SPECULAR uSpecular
#define T_SPECULAR_COS uSpecularCos
#define T_RIM_COLOR uRimColor
#define T_RIM uRim
#define T_RIM_WIDTH uRimWidth
#define T_RIM_LIT_ONLY uRimLitOnly
#endif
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
    float w = fwidth(t) * T_FEATHER;
#else
    float w = 0.0;
#endif
    vec3 f = T_BAND_COLORS[0];
    for (int i = 1; i < TONE_BANDS; i++) {
        f = mix(f, T_BAND_COLORS[i], toon_step(T_THRESHOLDS[i - 1], t, w));
    }
    c = base * f;
#elif TONE_MODE == 1
    ivec2 size = textureSize(uRamp, 0);
    int k = clamp(int((t * 0.5 + 0.5) * float(size.x)), 0, size.x - 1);
    c = base * texelFetch(uRamp, ivec2(k, 0), 0).rgb;
#elif TONE_MODE == 2
    vec3 kc = T_COOL + T_GOOCH_ALPHA * base;
    vec3 kw = T_WARM + T_GOOCH_BETA * base;
    c = mix(kc, kw, t * 0.5 + 0.5);
#elif TONE_MODE == 3
    c = base;
#else
    c = paper;
#endif
#ifdef SPECULAR
    vec3 h = normalize(l + v);
    float s = dot(n, h);                                   // thresholded at T_SPECULAR_COS: no pow()
#ifdef FEATHER
    float ws = fwidth(s) * T_FEATHER;
#else
    float ws = 0.0;
#endif
    c = mix(c, T_SPECULAR_COLOR, T_SPECULAR * toon_step(T_SPECULAR_COS, s, ws) * step(0.0, t));
#endif
#ifdef RIM
    float r = 1.0 - max(dot(n, v), 0.0);
#ifdef FEATHER
    float wr = fwidth(r) * T_FEATHER;
#else
    float wr = 0.0;
#endif
    float k_rim = toon_step(1.0 - T_RIM_WIDTH, r, wr) * (T_RIM_LIT_ONLY ? step(0.0, t) : 1.0);
    c = mix(c, T_RIM_COLOR, T_RIM * k_rim);
#endif
    return clamp(c, 0.0, 1.0);
}
