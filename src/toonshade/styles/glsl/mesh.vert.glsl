// The geometry pass of every built-in style: view-space position and normal
// (transformed with the normal matrix), uv, vertex colour, material.
in vec3 position;
in vec3 normal;
in vec2 uv;
in vec3 color;
in int material_id;

uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform mat3 normalMatrix;

out vec3 vViewPosition;
out vec3 vNormal;
out vec2 vUv;
out vec3 vColor;
flat out int vMaterial;

void main() {
    vec4 mv = modelViewMatrix * vec4(position, 1.0);
    vViewPosition = mv.xyz;
#ifdef ORIGINAL_NORMALS
    // the thesis's shipped shader: the normal through the whole MVP as a point (w = 1)
    vNormal = (projectionMatrix * modelViewMatrix * vec4(normal, 1.0)).xyz;
#else
    vNormal = normalMatrix * normal;
#endif
    vUv = uv;
    vColor = color;
    vMaterial = material_id;
    gl_Position = projectionMatrix * mv;
}
