// Pass 1 of the in-place ribbons (the target's alpha is 1 under the strokes):
// 1 - coverage x alpha into the target's alpha channel (colour mask: alpha
// only) with MIN blending, so overlapping capsules at joins count once.
#include "ribbon_shape.glsl"

out vec4 fragColor;

void main() {
    float c = ribbon_coverage(gl_FragCoord.xy) * vColor.a;
    if (c <= 0.0) discard;
    fragColor = vec4(0.0, 0.0, 0.0, 1.0 - c);
}
