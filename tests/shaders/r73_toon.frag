// Fragment half of the thesis-protocol cross-check shader (see r73_toon.vert).
//
// pass 1: depth, linear in view-space distance over [DEPTH_NEAR, DEPTH_FAR],
//         packed into 16 bits of the RGBA8 target (r = high byte, g = low
//         byte; b = the 8-bit depth the original kept, for looking at).
// pass 2: t = N.L mapped to four tones of the base colour (0, 0.6, 0.5):
//         f(t) = 0.5 (t <= -0.6), 0.7 (<= 0.1), 1.0 (<= 0.97), 3.0 (above),
//         clamped to 1 per channel.
// pass 3: the Sobel operator on the pass-1 depth at the 3x3 texel centres
//         around this pixel (texel = 1/aspect); t = sqrt(sx^2 + sy^2) > 0.02
//         is an edge and writes vec4(0.0) (black on the opaque canvas, as the
//         shipped shader did); any other pixel takes the pass-2 colour.
// Passes 1 and 2 see 1x1 dummies in tNormal/tToon and never read them.
//
// SHOW_PASS (a #define put in front of this text by the test) makes pass 3
// show the pass-1 (1) or pass-2 (2) texture as it samples it at vUv instead
// of merging, so that the cross-check can tell which pass disagrees.

#ifndef SHOW_PASS
#define SHOW_PASS 0
#endif

uniform int pass;
uniform sampler2D tNormal;   // pass 3: the pass-1 image (depth)
uniform sampler2D tToon;     // pass 3: the pass-2 image (tones)
uniform vec2 aspect;         // render-target size in pixels

varying vec2 vUv;
varying vec3 vNormal;
varying float vDistance;

#define DEPTH_NEAR 1.0
#define DEPTH_FAR 6.0
#define EDGE_THRESHOLD 0.02

const vec3 BASE_COLOR = vec3(0.0, 0.6, 0.5);
// the light, in world space, towards the light; moved to view space below
const vec3 LIGHT_WORLD = vec3(0.5, 0.7, 1.0);

vec4 packDepth(float depth) {
    float d16 = floor(clamp(depth, 0.0, 1.0) * 65535.0 + 0.5);
    float high = floor(d16 / 256.0);
    float low = d16 - high * 256.0;
    return vec4(high / 255.0, low / 255.0, depth, 1.0);
}

float unpackDepth(vec4 texel) {
    // exact for bytes: r, g are k / 255
    return (floor(texel.r * 255.0 + 0.5) * 256.0 + floor(texel.g * 255.0 + 0.5)) / 65535.0;
}

float depthAt(vec2 uv, float dx, float dy) {
    return unpackDepth(texture2D(tNormal, uv + vec2(dx, dy) / aspect));
}

float tone(float t) {
    if (t <= -0.6) return 0.5;
    if (t <= 0.1) return 0.7;
    if (t <= 0.97) return 1.0;
    return 3.0;
}

void main() {
    if (pass == 1) {
        gl_FragColor = packDepth((vDistance - DEPTH_NEAR) / (DEPTH_FAR - DEPTH_NEAR));
    } else if (pass == 2) {
        vec3 light = normalize((viewMatrix * vec4(LIGHT_WORLD, 0.0)).xyz);
        float t = dot(normalize(vNormal), light);
        gl_FragColor = vec4(min(tone(t) * BASE_COLOR, vec3(1.0)), 1.0);
    } else {
#if SHOW_PASS == 1
        gl_FragColor = texture2D(tNormal, vUv);
#elif SHOW_PASS == 2
        gl_FragColor = texture2D(tToon, vUv);
#else
        float tl = depthAt(vUv, -1.0, 1.0), t = depthAt(vUv, 0.0, 1.0), tr = depthAt(vUv, 1.0, 1.0);
        float l = depthAt(vUv, -1.0, 0.0), r = depthAt(vUv, 1.0, 0.0);
        float bl = depthAt(vUv, -1.0, -1.0), b = depthAt(vUv, 0.0, -1.0), br = depthAt(vUv, 1.0, -1.0);
        // Cx = [[1,0,-1],[2,0,-2],[1,0,-1]], Cy = [[1,2,1],[0,0,0],[-1,-2,-1]]
        float sx = tl + 2.0 * l + bl - tr - 2.0 * r - br;
        float sy = tl + 2.0 * t + tr - bl - 2.0 * b - br;
        if (sqrt(sx * sx + sy * sy) > EDGE_THRESHOLD) {
            gl_FragColor = vec4(0.0);
        } else {
            gl_FragColor = texture2D(tToon, vUv);
        }
#endif
    }
}
