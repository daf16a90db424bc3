// Pass 3 of the thesis: Sobel on the depth image, edges over the tones
// (drawn onto the tone image: non-edge fragments are discarded).
// Depth is the window depth (gl_FragCoord.z) quantised to uDepthLevels
// steps (255: the thesis's 8-bit texture; 0: full precision); texels
// outside the image clamp to the edge, as the original's textures did.
// With REMAP_DEPTH defined (camera "fit"), the depth is first re-expressed as the window
// depth the thesis's camera (near 1, far 10000) would give for the scene
// scaled by uDepthScale, so the 0.02 threshold means what it meant there
// whatever the model's size and the fitted near/far planes.
#extension GL_ARB_texture_gather : enable
uniform sampler2D uDepth;
uniform float uDepthLevels;
uniform float uThreshold;        // thesis: 0.02
uniform vec4 uEdgeColor;         // thesis: black
uniform int uStride;             // neighbour distance in texels (the ssaa factor; 1 = the thesis)
uniform vec2 uNearFar;           // of the camera that drew the depth
uniform float uDepthScale;       // view distances are multiplied by this

const float THESIS_NEAR = 1.0;
const float THESIS_FAR = 10000.0;

float thesisDepth(float d) {
#ifdef REMAP_DEPTH
    if (d < 1.0) {
        float n = uNearFar.x, f = uNearFar.y;
        float z = 2.0 * n * f / ((f + n) - (2.0 * d - 1.0) * (f - n)) * uDepthScale;
        float ndc = (THESIS_FAR + THESIS_NEAR) / (THESIS_FAR - THESIS_NEAR)
                  - 2.0 * THESIS_FAR * THESIS_NEAR / ((THESIS_FAR - THESIS_NEAR) * z);
        d = 0.5 * ndc + 0.5;
    }
#endif
    return d;
}

out vec4 fragColor;

vec4 quantise(vec4 d) {
    d = vec4(thesisDepth(d.x), thesisDepth(d.y), thesisDepth(d.z), thesisDepth(d.w));
    return uDepthLevels > 0.0 ? floor(d * uDepthLevels + 0.5) / uDepthLevels : d;
}

float depthAt(ivec2 p, ivec2 last) {
    return quantise(vec4(texelFetch(uDepth, clamp(p, ivec2(0), last), 0).r)).x;
}

void main() {
#if defined(GL_ARB_texture_gather) && !defined(STRIDED)
    // Four gathers of 2x2 texels around the pixel's corners cover its 3x3
    // neighbourhood (the sampler clamps to the edge). Gather order: x = (0,1),
    // y = (1,1), z = (1,0), w = (0,0) of the block, (0,0) = its lower left.
    vec2 texel = 1.0 / vec2(textureSize(uDepth, 0));
    vec2 corner = floor(gl_FragCoord.xy) * texel;           // lower-left corner of this pixel
    vec4 lowLeft = quantise(textureGather(uDepth, corner));                          // l, c, b, bl
    vec4 upRight = quantise(textureGather(uDepth, corner + texel));                  // t, tr, r, c
    vec4 lowRight = quantise(textureGather(uDepth, corner + vec2(texel.x, 0.0)));    // c, r, br, b
    vec4 upLeft = quantise(textureGather(uDepth, corner + vec2(0.0, texel.y)));      // tl, t, c, l
    float tl = upLeft.x, t = upRight.x, tr = upRight.y;
    float l = lowLeft.x, r = upRight.z;
    float bl = lowLeft.w, b = lowLeft.z, br = lowRight.z;
#else
    // STRIDED: supersampled, neighbours uStride texels apart, so the edges
    // found are those of the image at output size, drawn anti-aliased
#ifdef STRIDED
    int k = uStride;
#else
    int k = 1;
#endif
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(uDepth, 0) - 1;
    float tl = depthAt(p + ivec2(-k,  k), last);
    float t  = depthAt(p + ivec2( 0,  k), last);
    float tr = depthAt(p + ivec2( k,  k), last);
    float l  = depthAt(p + ivec2(-k,  0), last);
    float r  = depthAt(p + ivec2( k,  0), last);
    float bl = depthAt(p + ivec2(-k, -k), last);
    float b  = depthAt(p + ivec2( 0, -k), last);
    float br = depthAt(p + ivec2( k, -k), last);
#endif
    // Cx = [[1,0,-1],[2,0,-2],[1,0,-1]], Cy = [[1,2,1],[0,0,0],[-1,-2,-1]] (row 0 = top)
    float sx = tl + 2.0 * l + bl - tr - 2.0 * r - br;
    float sy = tl + 2.0 * t + tr - bl - 2.0 * b - br;
    if (sqrt(sx * sx + sy * sy) > uThreshold) {
        fragColor = uEdgeColor;
    } else {
        discard;
    }
}
