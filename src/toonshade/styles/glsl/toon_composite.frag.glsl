// The one full-screen pass of toonshade's own styles: ink lines from the
// line G-buffer (toon_pack.glsl, toon_lines.glsl), blended over the shaded
// image of the geometry pass; pixels without line are discarded.
#include "toon_pack.glsl"
#include "toon_noise.glsl"
#include "toon_lines.glsl"

uniform vec4 uLineColor;           // rgb, opacity
uniform float uWobble;             // target pixels of displacement
uniform float uWobbleScale;        // output pixels between wobbles
uniform float uPressure;           // 0..1: how much the width varies along a line
uniform float uPencil;             // 0..1: grain in the lines

out vec4 fragColor;

void main() {
    vec2 px = gl_FragCoord.xy;
    ivec2 q = ivec2(px);
    float half_width = uLineHalf;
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
    if (cover <= 0.0) discard;
    fragColor = vec4(uLineColor.rgb, cover);
}
