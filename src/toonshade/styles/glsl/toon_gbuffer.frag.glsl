// The one geometry pass of toonshade's own styles: the G-buffer of toon_pack.glsl.
#include "common.glsl"
#include "material.glsl"
#include "toon_pack.glsl"

in vec3 vViewPosition;
in vec3 vNormal;
in vec2 vUv;
in vec3 vColor;
flat in int vMaterial;

layout(location = 0) out vec4 gColor;
layout(location = 1) out vec4 gGeom;

void main() {
    vec3 n = toon_facing_normal(vNormal);
    gColor = vec4(toon_base_color(vMaterial, vUv, vColor), 1.0);
    vec3 f = normalize(cross(dFdx(vViewPosition), dFdy(vViewPosition)));
    f = dot(f, vViewPosition) > 0.0 ? -f : f;             // towards the viewer
    gGeom = vec4(toon_oct_encode(n), 1.0 / max(-vViewPosition.z, 1e-6), toon_pack_face(f, vMaterial));
}
