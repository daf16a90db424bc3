// The background of a style with paper grain: the paper colour, grained.
#include "toon_noise.glsl"
#include "toon_paper.glsl"

uniform vec4 uBackground;          // alpha 0: transparent

out vec4 fragColor;

void main() {
    fragColor = vec4(uBackground.rgb * toon_paper(gl_FragCoord.xy), uBackground.a);
}
