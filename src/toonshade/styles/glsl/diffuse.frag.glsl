// The thesis's "simpler shader": C = (N . L) B, one pass.
#include "common.glsl"
#include "material.glsl"

in vec3 vNormal;
in vec2 vUv;
in vec3 vColor;
flat in int vMaterial;

uniform vec3 lightDirection;     // view space, unit
uniform float uAmbient;          // added to N.L (0 = the thesis's formula)

out vec4 fragColor;

void main() {
    vec3 n = toon_facing_normal(vNormal);
    float t = max(toon_lambert(n, lightDirection), 0.0);
    vec3 b = toon_base_color(vMaterial, vUv, vColor);
    fragColor = vec4(clamp((t + uAmbient) * b, 0.0, 1.0), 1.0);
}
