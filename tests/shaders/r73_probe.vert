// A thesis-protocol probe of three.js r73's built-ins, for the r73 cross-check
// (tests/test_r73_render.py): every uniform and attribute three.js puts in
// front of a ShaderMaterial (thesis.md section 3) reaches the image, so a
// difference in any of them between toonshade and r73 shows in the pixels.
//   modelMatrix, cameraPosition -> world-space view direction (pass 2)
//   viewMatrix                  -> view-space distance       (pass 2)
//   normalMatrix, normal        -> view-space normal         (pass 1)
//   uv                          -> a model without UVs reads (0, 0) (pass 2);
//                                  the pass-3 plane's 0..1 (pass 3)
//   modelViewMatrix, projectionMatrix, position -> where everything lands

uniform int pass;

varying vec3 vWorld;
varying vec3 vViewNormal;
varying vec2 vUv;

void main() {
    vUv = uv;
    vWorld = (modelMatrix * vec4(position, 1.0)).xyz;
    vViewNormal = normalMatrix * normal;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}
