// Helpers shared by toonshade's own shaders.

// Unit normal facing the viewer (view space): flipped on back faces, so
// open meshes drawn without culling still shade their inside.
vec3 toon_facing_normal(vec3 n) {
    n = normalize(n);
    return gl_FrontFacing ? n : -n;
}

// Lambert term N.L of unit vectors, not clamped (the thesis's t).
float toon_lambert(vec3 n, vec3 l) {
    return dot(n, l);
}
