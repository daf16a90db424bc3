// Passes 1 and 2 of the thesis fused into one geometry pass: the depth goes
// to the depth attachment (read by the merge pass), the tone to colour.
#include "common.glsl"
#include "material.glsl"
#include "thesis_tone.glsl"

in vec3 vNormal;
in vec2 vUv;
in vec3 vColor;
flat in int vMaterial;

uniform vec3 lightDirection;     // view space, unit

out vec4 fragColor;

void main() {
    vec3 n = normalize(vNormal);
    float t = toon_lambert(n, lightDirection);
    fragColor = vec4(thesis_tone(t, toon_base_color(vMaterial, vUv, vColor)), 1.0);
}
