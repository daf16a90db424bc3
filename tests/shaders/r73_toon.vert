// A thesis-protocol user shader (../shared/docs/thesis.md section 3), written
// for the three.js r73 cross-check (tests/test_r73_render.py).
//
// Three.js r73 ShaderMaterial dialect, GLSL ES 1.00: three.js (and toonshade)
// put modelMatrix, modelViewMatrix, projectionMatrix, viewMatrix,
// normalMatrix, cameraPosition, position, normal and uv in front of it.
// One program serves the three passes, told apart by the uniform `pass`:
//   1 the model's depth, 2 the four-tone shading, 3 the full-screen merge
//   (pass 3 draws a plane of the canvas size, uv 0..1, through an
//   orthographic camera).

uniform int pass;

varying vec2 vUv;
varying vec3 vNormal;      // view space (normal matrix: unlike the original's MVP)
varying float vDistance;   // distance in front of the camera, view space

void main() {
    vUv = uv;
    vec4 viewPosition = modelViewMatrix * vec4(position, 1.0);
    vNormal = normalMatrix * normal;
    vDistance = -viewPosition.z;
    gl_Position = projectionMatrix * viewPosition;
}
