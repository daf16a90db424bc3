// Pass 1: coverage of the stroke union. Each fragment writes its capsule's
// coverage (from the distance to the centre line, 1 in the core, falling to 0
// over one pixel at the rim) times the stroke's alpha; blending takes the
// maximum, so overlapping capsules at joins count once.
#include "ribbon_shape.glsl"

out vec4 fragColor;

void main() {
    float c = ribbon_coverage(gl_FragCoord.xy) * vColor.a;
    if (c <= 0.0) discard;
    fragColor = vec4(c, 0.0, 0.0, 1.0);
}
