// The base colour B of a fragment: one fixed colour (uColorMode 0) or the
// model's own (uColorMode 1): its material colour, times the base-colour
// texture of the textured material, times the vertex colour when present.
// Set these uniforms from Python with styles.base.bind_base_color().
// With MATERIAL_CONSTANTS the mode, vertex-colour flag and textured
// material are compile-time constants (K_COLOR_MODE, K_HAS_VERTEX_COLOR,
// K_TEXTURED_MATERIAL; toonshade's own styles: on llvmpipe a uniform costs
// more than a constant). Without it (diffuse, thesis) they are uniforms.
#ifdef MATERIAL_CONSTANTS
const int uColorMode = K_COLOR_MODE;
const bool uHasVertexColor = K_HAS_VERTEX_COLOR;
const int uTexturedMaterial = K_TEXTURED_MATERIAL;
#else
uniform int uColorMode;
uniform bool uHasVertexColor;
uniform int uTexturedMaterial;       // -1: no texture
#endif
uniform vec3 uBaseColor;
uniform sampler2D uMaterialColors;   // M x 1, texel m = colour of material m
uniform sampler2D uMaterialTexture;

vec3 toon_base_color(int material, vec2 uv, vec3 vertexColor) {
    if (uColorMode == 0) {
        return uBaseColor;
    }
    int last = textureSize(uMaterialColors, 0).x - 1;
    vec3 c = texelFetch(uMaterialColors, ivec2(clamp(material, 0, last), 0), 0).rgb;
#ifdef MATERIAL_CONSTANTS
    if (K_TEXTURED_MATERIAL >= 0 && material == uTexturedMaterial) {   // folds away without a texture
#else
    if (material == uTexturedMaterial) {
#endif
        c *= texture(uMaterialTexture, uv).rgb;
    }
    if (uHasVertexColor) {
        c *= vertexColor;
    }
    return c;
}
