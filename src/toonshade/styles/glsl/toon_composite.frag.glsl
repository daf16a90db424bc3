// The one full-screen pass of toonshade's own styles: ink lines from the
// line G-buffer (toon_pack.glsl, toon_lines.glsl), blended over the shaded
// image of the geometry pass; pixels without line are discarded.
#ifdef QUAD_FETCH
#extension GL_ARB_derivative_control : enable
#endif
#ifdef GL_ARB_derivative_control
#define TOON_DDX dFdxFine
#define TOON_DDY dFdyFine
#else
#define TOON_DDX dFdx
#define TOON_DDY dFdy
#endif
#include "toon_pack.glsl"
#include "toon_noise.glsl"
#include "toon_lines.params.glsl"
#include "toon_lines.glsl"


out vec4 fragColor;

void main() {
    vec2 px = gl_FragCoord.xy;
    ivec2 q = ivec2(px);
    float half_width = uLineHalf;
#if defined(WOBBLE) || defined(PRESSURE)
#ifdef QUAD_FETCH
    // one displacement per 2x2 quad (the line search shares fetches within it)
    vec2 sg;
    ivec2 o;
    toon_quad(sg, o);
    vec3 wn = toon_smooth_noise(px - 0.5 * vec2(o), uWobbleScale);     // at the quad's centre
#else
    vec3 wn = toon_smooth_noise(px, uWobbleScale);
#endif
#endif
#ifdef WOBBLE
#ifdef QUAD_FETCH
    q += ivec2(floor(0.5 + uWobble * wn.xy));
#else
    q = ivec2(floor(px + uWobble * wn.xy));
#endif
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
