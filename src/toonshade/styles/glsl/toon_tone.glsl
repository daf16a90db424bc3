// Tone of a G-buffer pixel: the light term t = N.L (view space) mapped to a
// colour that multiplies the base colour.
//   TONE_MODE 0  bands: uBands bands split at uThresholds (increasing N.L),
//                band i multiplies by uBandColors[i] (factor x shade colour);
//                uFeather > 0 softens the band edges over that many pixels
//   TONE_MODE 1  ramp: a gradient map image, nearest-sampled at (t + 1) / 2
//   TONE_MODE 2  gooch: cool-to-warm, Gooch et al. 1998
//   TONE_MODE 3  flat: the base colour
//   TONE_MODE 4  none: the paper (background) colour, for ink drawings
// SPECULAR adds a hard specular band, RIM a rim light.
#define MAX_BANDS 8
uniform int uBands;
uniform float uThresholds[MAX_BANDS - 1];
uniform vec3 uBandColors[MAX_BANDS];
uniform float uFeather;            // target pixels
uniform sampler2D uRamp;
uniform vec3 uWarm;                // k_warm = warm + beta * base
uniform vec3 uCool;                // k_cool = cool + alpha * base
uniform float uGoochAlpha;
uniform float uGoochBeta;
uniform vec3 uSpecularColor;
uniform float uSpecular;           // strength 0..1
uniform float uSpecularSize;       // threshold on (N.H)^uShininess
uniform float uShininess;
uniform vec3 uRimColor;
uniform float uRim;                // strength 0..1
uniform float uRimWidth;           // band width in 1 - N.V
uniform bool uRimLitOnly;

float toon_step(float edge, float x, float w) {
    return w > 0.0 ? smoothstep(edge - 0.5 * w, edge + 0.5 * w, x) : step(edge, x);
}

vec3 toon_tone(vec3 n, vec3 l, vec3 base, vec3 paper) {
    float t = dot(n, l);
    vec3 c;
#if TONE_MODE == 0
    float w = uFeather > 0.0 ? fwidth(t) * uFeather : 0.0;
    vec3 f = uBandColors[0];
    for (int i = 1; i < MAX_BANDS; i++) {
        if (i >= uBands) break;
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
    vec3 h = normalize(l + vec3(0.0, 0.0, 1.0));
    float s = pow(max(dot(n, h), 0.0), uShininess);
    float ws = uFeather > 0.0 ? fwidth(s) * uFeather : 0.0;
    c = mix(c, uSpecularColor, uSpecular * toon_step(uSpecularSize, s, ws) * step(0.0, t));
#endif
#ifdef RIM
    float r = 1.0 - max(n.z, 0.0);
    float wr = uFeather > 0.0 ? fwidth(r) * uFeather : 0.0;
    float k_rim = toon_step(1.0 - uRimWidth, r, wr);
    if (uRimLitOnly) k_rim *= step(0.0, t);
    c = mix(c, uRimColor, uRim * k_rim);
#endif
    return clamp(c, 0.0, 1.0);
}
