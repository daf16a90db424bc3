// Fragment half of the built-ins probe (see r73_probe.vert).
// pass 1: the view-space normal as a colour;
// pass 2: red = view-space distance (through viewMatrix), green = 0.5 + uv.x
//         (0.5 where the model has no UVs), blue = the view direction's
//         height (through modelMatrix and cameraPosition);
// pass 3: left of the middle the pass-1 image, right of it the pass-2 image
//         (split with aspect and gl_FragCoord), each sampled at vUv.

uniform int pass;
uniform sampler2D tNormal;
uniform sampler2D tToon;
uniform vec2 aspect;

varying vec3 vWorld;
varying vec3 vViewNormal;
varying vec2 vUv;

void main() {
    if (pass == 1) {
        gl_FragColor = vec4(normalize(vViewNormal) * 0.5 + 0.5, 1.0);
    } else if (pass == 2) {
        float distance = -(viewMatrix * vec4(vWorld, 1.0)).z;
        vec3 toCamera = normalize(cameraPosition - vWorld);
        gl_FragColor = vec4(clamp(distance - 1.7, 0.0, 1.0), 0.5 + vUv.x, clamp(toCamera.y + 0.2, 0.0, 1.0), 1.0);
    } else if (gl_FragCoord.x < 0.5 * aspect.x) {
        gl_FragColor = texture2D(tNormal, vUv);
    } else {
        gl_FragColor = texture2D(tToon, vUv);
    }
}
