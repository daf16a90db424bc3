// Pass 3 of the thesis: Sobel on the depth image, edges over the tones
// (drawn onto the tone image: non-edge fragments are discarded).
// Depth is the window depth (gl_FragCoord.z) quantised to uDepthLevels
// steps (255: the thesis's 8-bit texture; 0: full precision); texels
// outside the image clamp to the edge, as the original's textures did.
// With uRemap (camera "fit"), the depth is first re-expressed as the window
// depth the thesis's camera (near 1, far 10000) would give for the scene
// scaled by uDepthScale, so the 0.02 threshold means what it meant there
// whatever the model's size and the fitted near/far planes.
uniform sampler2D uDepth;
uniform float uDepthLevels;
uniform float uThreshold;        // thesis: 0.02
uniform vec4 uEdgeColor;         // thesis: black
uniform bool uRemap;
uniform vec2 uNearFar;           // of the camera that drew the depth
uniform float uDepthScale;       // view distances are multiplied by this

const float THESIS_NEAR = 1.0;
const float THESIS_FAR = 10000.0;

float thesisDepth(float d) {
    if (!uRemap || d >= 1.0) {
        return d;
    }
    float n = uNearFar.x, f = uNearFar.y;
    float z = 2.0 * n * f / ((f + n) - (2.0 * d - 1.0) * (f - n)) * uDepthScale;
    float ndc = (THESIS_FAR + THESIS_NEAR) / (THESIS_FAR - THESIS_NEAR)
              - 2.0 * THESIS_FAR * THESIS_NEAR / ((THESIS_FAR - THESIS_NEAR) * z);
    return 0.5 * ndc + 0.5;
}

out vec4 fragColor;

float depthAt(ivec2 p, ivec2 last) {
    float d = thesisDepth(texelFetch(uDepth, clamp(p, ivec2(0), last), 0).r);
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
