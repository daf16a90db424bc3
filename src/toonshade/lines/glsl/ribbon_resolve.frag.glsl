// Pass 2: the stroke colour at the coverage of pass 1, blended over the
// image once per pixel (the depth test lets the first fragment through).
#include "ribbon_shape.glsl"

uniform sampler2D uCoverage;
out vec4 fragColor;

void main() {
    float c = texelFetch(uCoverage, ivec2(gl_FragCoord.xy), 0).r;
    if (c <= 0.0) discard;
    fragColor = vec4(vColor.rgb, c);
}
