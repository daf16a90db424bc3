// The thesis application's shipped shader as its figures show it (three.js r73
// ShaderMaterial, GLSL ES 1.00): the normal goes through the whole MVP matrix
// as a point (w = 1), the bug thesis.md records. toonshade's thesis.vert does
// it right; this file exists to redraw the thesis's own figures.
varying vec3 vNormal;
varying vec2 vUv;

void main() {
    vUv = uv;
    vNormal = (projectionMatrix * modelViewMatrix * vec4(normal, 1.0)).xyz;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}
