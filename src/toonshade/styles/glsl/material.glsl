// The base colour B of a fragment: one fixed colour (uColorMode 0) or the
// model's own (uColorMode 1): its material colour, times the base-colour
// texture of the textured material, times the vertex colour when present.
// Set these uniforms from Python with styles.base.bind_base_color().
// The mode, vertex-colour flag and textured material are the parameter table
// styles.base.MATERIAL: uniforms, or compile-time constants in toonshade's
// own styles' constants build (on llvmpipe a uniform costs more than a
// constant: without a texture its branch folds away).
#include "material.params.glsl"
uniform vec3 uBaseColor;
uniform sampler2D uMaterialColors;   // M x 1, texel m = colour of material m
uniform sampler2D uMaterialTexture;

vec3 toon_base_color(int material, vec2 uv, vec3 vertexColor) {
    if (uColorMode == 0) {
        return uBaseColor;
    }
    int last = textureSize(uMaterialColors, 0).x - 1;
    vec3 c = texelFetch(uMaterialColors, ivec2(clamp(material, 0, last), 0), 0).rgb;
    if (uTexturedMaterial >= 0 && material == uTexturedMaterial) {   // a constant -1 folds it away
        c *= texture(uMaterialTexture, uv).rgb;
    }
    if (uHasVertexColor) {
        c *= vertexColor;
    }
    return c;
}
