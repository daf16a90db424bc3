// The thesis application's shipped fragment shader as its figures show it: the light
// vector (6, 4, -7) used untransformed against thesis_original.vert's normals.
// pass 1: depth into the first image; pass 2: four tones of the base colour;
// pass 3: Sobel on the depth image (threshold 0.02), black edges over the tones.
uniform int pass;
uniform sampler2D tNormal;   // pass 3: the pass-1 image (depth)
uniform sampler2D tToon;     // pass 3: the pass-2 image (tones)
uniform vec2 aspect;         // size of the images in pixels

varying vec3 vNormal;
varying vec2 vUv;

const vec3 baseColor = vec3(0.0, 0.6, 0.5);
// The original's constant light vector, used as it is (not moved into view space).
const vec3 light = vec3(6.0, 4.0, -7.0);

float depthAt(float dx, float dy) {
    return texture2D(tNormal, vUv + vec2(dx, dy) / aspect).r;
}

void main() {
    if (pass == 1) {
        gl_FragColor = vec4(vec3(gl_FragCoord.z), 1.0);
    } else if (pass == 2) {
        vec3 n = normalize(vNormal);
        vec3 l = normalize(light);
        float t = dot(n, l);
        float f = 3.0;
        if (t <= -0.6) {
            f = 0.5;
        } else if (t <= 0.1) {
            f = 0.7;
        } else if (t <= 0.97) {
            f = 1.0;
        }
        gl_FragColor = vec4(clamp(f * baseColor, 0.0, 1.0), 1.0);
    } else {
        // Cx = [[1,0,-1],[2,0,-2],[1,0,-1]], Cy = [[1,2,1],[0,0,0],[-1,-2,-1]]
        float sx = depthAt(-1.0, 1.0) + 2.0 * depthAt(-1.0, 0.0) + depthAt(-1.0, -1.0)
                 - depthAt(1.0, 1.0) - 2.0 * depthAt(1.0, 0.0) - depthAt(1.0, -1.0);
        float sy = depthAt(-1.0, 1.0) + 2.0 * depthAt(0.0, 1.0) + depthAt(1.0, 1.0)
                 - depthAt(-1.0, -1.0) - 2.0 * depthAt(0.0, -1.0) - depthAt(1.0, -1.0);
        if (sqrt(sx * sx + sy * sy) > 0.02) {
            gl_FragColor = vec4(0.0);
        } else {
            gl_FragColor = texture2D(tToon, vUv);
        }
    }
}
