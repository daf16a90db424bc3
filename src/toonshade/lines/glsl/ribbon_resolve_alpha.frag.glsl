// Pass 2 of the in-place ribbons: the stroke colour blended at the coverage
// pass 1 left in the destination's alpha (rgb = colour x (1 - a) + dst x a),
// which the first fragment of each pixel sets back to 1 (alpha: ONE, ZERO),
// so the pixels after it keep their colour: the union drawn once per pixel.
#include "ribbon_shape.glsl"

out vec4 fragColor;

void main() {
    fragColor = vec4(vColor.rgb, 1.0);
}
