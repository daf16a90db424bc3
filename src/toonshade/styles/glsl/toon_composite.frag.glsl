// The one full-screen pass of toonshade's own styles: tone, hatching, paper
// and ink lines from the G-buffer (toon_pack.glsl), into the style's target.
#include "toon_pack.glsl"
#include "toon_noise.glsl"
#include "toon_tone.glsl"
#ifdef LINES
#include "toon_lines.glsl"
#else
uniform sampler2D uGeom;
#endif
#ifdef HATCH_LAYERS
#include "toon_hatching.glsl"
#endif
#ifdef PAPER
#include "toon_paper.glsl"
#endif

uniform sampler2D uColor;
uniform vec3 lightDirection;       // view space, unit
uniform vec4 uBackground;          // alpha 0: transparent
uniform vec4 uLineColor;           // rgb, opacity
uniform float uWobble;             // target pixels of displacement
uniform float uWobbleScale;        // output pixels between wobbles
uniform float uPressure;           // 0..1: how much the width varies along a line
uniform float uPencil;             // 0..1: grain in the lines
uniform vec4 uHatchColor;          // rgb, opacity

out vec4 fragColor;

void main() {
    vec2 px = gl_FragCoord.xy;
    ivec2 p = ivec2(px);
    vec4 g = texelFetch(uGeom, p, 0);
    vec3 paper = uBackground.rgb;
    vec4 col = uBackground;
    if (g.z > 0.0) {
        vec3 n = toon_oct_decode(g.xy);
        vec3 base = texelFetch(uColor, p, 0).rgb;
        col = vec4(toon_tone(n, lightDirection, base, paper), 1.0);
#ifdef HATCH_LAYERS
        float v = clamp(dot(n, lightDirection) * 0.5 + 0.5, 0.0, 1.0);
        col.rgb = mix(col.rgb, uHatchColor.rgb, uHatchColor.a * toon_hatching(px, v));
#endif
    }
#ifdef PAPER
    col.rgb *= toon_paper(px);
#endif
#ifdef LINES
    float half_width = uLineHalf;
    ivec2 q = p;
#if defined(WOBBLE) || defined(PRESSURE)
    vec3 wn = toon_smooth_noise(px, uWobbleScale);
#endif
#ifdef WOBBLE
    q = ivec2(floor(px + uWobble * wn.xy));
#endif
#ifdef PRESSURE
    half_width *= 1.0 - uPressure * (0.5 + 0.5 * wn.z);
#endif
    float cover = toon_line_coverage(q, half_width) * uLineColor.a;
#ifdef PENCIL
    cover *= 1.0 - uPencil * toon_grain(px, 1.0);
#endif
    // straight alpha: the line over what is there (the background may be transparent)
    float a = cover + col.a * (1.0 - cover);
    col.rgb = a > 0.0 ? (uLineColor.rgb * cover + col.rgb * col.a * (1.0 - cover)) / a : col.rgb;
    col.a = a;
#endif
    fragColor = col;
}
