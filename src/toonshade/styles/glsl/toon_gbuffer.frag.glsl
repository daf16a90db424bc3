// The one geometry pass of toonshade's own styles. It writes
//   location 0: the shaded colour (tone, hatching, paper grain), into the style's target
//   location 1: the line G-buffer of toon_pack.glsl (depth, face normal, material)
// Tone is computed here, per drawn fragment with the interpolated normal,
// rather than in the full-screen pass: on a software rasteriser that keeps
// the full-screen pass down to the lines (toon_composite.frag.glsl).
#include "common.glsl"
#include "material.glsl"
#include "toon_pack.glsl"
#include "toon_noise.glsl"
#include "toon_tone.glsl"
#ifdef HATCH_LAYERS
#include "toon_hatching.glsl"
#endif
#ifdef PAPER
#include "toon_paper.glsl"
#endif

in vec3 vViewPosition;
in vec3 vNormal;
in vec2 vUv;
in vec3 vColor;
flat in int vMaterial;

uniform vec3 uPaperColor;          // the background
uniform vec4 uHatchColor;          // rgb, opacity
uniform mat4 uObjectFromView;      // inverse model-view: object-space hatching

layout(location = 0) out vec4 fragColor;
layout(location = 1) out vec4 gGeom;

void main() {
    vec3 n = toon_facing_normal(vNormal);
    vec3 base = toon_base_color(vMaterial, vUv, vColor);
    vec3 col = toon_tone(n, lightDirection, normalize(-vViewPosition), base, uPaperColor);
#ifdef HATCH_LAYERS
    float v = clamp(dot(n, lightDirection) * 0.5 + 0.5, 0.0, 1.0);
#ifdef HATCH_OBJECT
    vec3 obj = (uObjectFromView * vec4(vViewPosition, 1.0)).xyz;
#else
    vec3 obj = vec3(0.0);
#endif
    col = mix(col, uHatchColor.rgb, uHatchColor.a * toon_hatching(gl_FragCoord.xy, obj, v));
#endif
#ifdef PAPER
    col *= toon_paper(gl_FragCoord.xy);
#endif
    fragColor = vec4(col, 1.0);
    vec3 f = normalize(cross(dFdx(vViewPosition), dFdy(vViewPosition)));
    f = dot(f, vViewPosition) > 0.0 ? -f : f;             // towards the viewer
    gGeom = toon_pack_lines(-vViewPosition.z, f, vMaterial);
}
