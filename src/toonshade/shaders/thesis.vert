// toonshade's thesis-protocol vertex shader (three.js r73 ShaderMaterial, GLSL ES 1.00).
// Written from thesis.md; one program serves all three passes. Unlike the
// original, the normal goes through the normal matrix.
varying vec3 vNormal;
varying vec2 vUv;

void main() {
    vUv = uv;
    vNormal = normalize(normalMatrix * normal);
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}
