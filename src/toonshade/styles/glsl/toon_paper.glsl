// Paper grain: the colour under (and on) everything is darkened by a fine
// grain (toon_noise.glsl), uPaperGrain = its strength.
uniform float uPaperGrain;         // 0..1
uniform float uPaperScale;         // output pixels per grain

float toon_paper(vec2 px) {
    return 1.0 - uPaperGrain * toon_grain(px, uPaperScale);
}
