// Pass 2 of the thesis: four tones f(t) of the base colour, t = N . L,
// f = uFactors[i] for t <= uBands[i] (i = 0..2), uFactors[3] above; clamped.
uniform vec3 uBands;      // thesis: -0.6, 0.1, 0.97
uniform vec4 uFactors;    // thesis: 0.5, 0.7, 1.0, 3.0

vec3 thesis_tone(float t, vec3 base) {
    float f = t <= uBands.x ? uFactors.x
            : t <= uBands.y ? uFactors.y
            : t <= uBands.z ? uFactors.z
            : uFactors.w;
    return clamp(f * base, 0.0, 1.0);
}
