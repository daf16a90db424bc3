// Paper grain: the colour under (and on) everything is darkened by a fine,
// slightly fibrous grain (toon_noise.glsl), uPaperGrain = its strength.
uniform float uPaperGrain;         // 0..1
uniform float uPaperScale;         // output pixels per grain

float toon_paper(vec2 px) {
    float g = toon_grain(px, uPaperScale);
    float fibre = toon_grain(vec2(px.x * 0.35, px.y * 1.6) + 91.0, uPaperScale * 2.0);
    return 1.0 - uPaperGrain * (0.7 * g + 0.3 * fibre);
}
