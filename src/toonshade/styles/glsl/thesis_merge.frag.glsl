// Pass 3 of the thesis: Sobel on the depth image, edges over the tones
// (drawn onto the tone image: non-edge fragments are discarded).
// Depth is the window depth (gl_FragCoord.z) quantised to uDepthLevels
// steps (255: the thesis's 8-bit texture; 0: full precision); texels
// outside the image clamp to the edge, as the original's textures did.
uniform sampler2D uDepth;
uniform float uDepthLevels;
uniform float uThreshold;        // thesis: 0.02
uniform vec4 uEdgeColor;         // thesis: black

out vec4 fragColor;

float depthAt(ivec2 p, ivec2 last) {
    float d = texelFetch(uDepth, clamp(p, ivec2(0), last), 0).r;
    return uDepthLevels > 0.0 ? floor(d * uDepthLevels + 0.5) / uDepthLevels : d;
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(uDepth, 0) - 1;
    float tl = depthAt(p + ivec2(-1,  1), last);
    float t  = depthAt(p + ivec2( 0,  1), last);
    float tr = depthAt(p + ivec2( 1,  1), last);
    float l  = depthAt(p + ivec2(-1,  0), last);
    float r  = depthAt(p + ivec2( 1,  0), last);
    float bl = depthAt(p + ivec2(-1, -1), last);
    float b  = depthAt(p + ivec2( 0, -1), last);
    float br = depthAt(p + ivec2( 1, -1), last);
    // Cx = [[1,0,-1],[2,0,-2],[1,0,-1]], Cy = [[1,2,1],[0,0,0],[-1,-2,-1]] (row 0 = top)
    float sx = tl + 2.0 * l + bl - tr - 2.0 * r - br;
    float sy = tl + 2.0 * t + tr - bl - 2.0 * b - br;
    if (sqrt(sx * sx + sy * sy) > uThreshold) {
        fragColor = uEdgeColor;
    } else {
        discard;
    }
}
