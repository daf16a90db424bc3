// Procedural hatching in the manner of a tonal art map (Praun et al. 2001):
// up to HATCH_LAYERS families of parallel strokes in directions uHatchDirs
// (each turned by hatching.turn from the last); layer i appears below the light level
// uHatchLevels[i] and its strokes thicken as the tone darkens, so darker
// bands get cross-hatching. Strokes are uHatchSpacing output pixels apart
// (the density), wobble a little and come in segments (toon_noise.glsl).
// In screen space the pattern is fixed to the image; in object space
// (HATCH_OBJECT) the strokes are where parallel planes of the model's own
// space cut its surface, so they stick to the model as it turns (their
// spacing is set in pixels at the model's centre).
uniform float uHatchSpacing;       // target pixels between strokes
uniform float uHatchWidth;         // target pixels, the darkest stroke
uniform vec2 uHatchDirs[3];        // unit stroke directions of the layers
uniform float uHatchLevels[3];     // light levels (0..1) where layers 1..3 start
uniform float uHatchJitter;        // 0..1
uniform float uHatchUnits;         // object space: model units per target pixel at its centre

// coverage 0..1 of the hatching at target pixel `px`, model-space point
// `obj`, for light level `v` (0 dark .. 1 lit)
float toon_hatching(vec2 px, vec3 obj, float v) {
    if (v >= max(max(uHatchLevels[0], uHatchLevels[1]), uHatchLevels[2])) return 0.0;   // lit: no strokes
    vec3 wn = toon_smooth_noise(px, 3.0 * uHatchSpacing / uPixelScale);
    float cover = 0.0;
    for (int i = 0; i < HATCH_LAYERS; i++) {
        float dark = clamp((uHatchLevels[i] - v) / max(uHatchLevels[i], 1e-3) * 2.5, 0.0, 1.0);
        if (dark <= 0.0) continue;
        vec2 dir = uHatchDirs[i];
#ifdef HATCH_OBJECT
        // planes across the model's (x, y) directions, tilted a little towards z
        vec3 obj_px = obj / uHatchUnits;
        float across = dot(obj_px, normalize(vec3(-dir.y, dir.x, 0.35))) / uHatchSpacing + uHatchJitter * 0.35 * wn[i];
        float along = dot(obj_px, vec3(dir, 0.0));
#else
        float across = dot(px, vec2(-dir.y, dir.x)) / uHatchSpacing + uHatchJitter * 0.35 * wn[i];
        float along = dot(px, dir);
#endif
        float d = abs(fract(across) - 0.5) * uHatchSpacing;            // pixels to the stroke's centre
        float w = uHatchWidth * dark * (1.0 - 0.5 * uHatchJitter * (0.5 + 0.5 * wn[(i + 1) % 3]));
        float stroke = clamp(0.5 * w - d + 0.5, 0.0, 1.0);
        // strokes are segments about 4 spacings long: a segment is drawn when its
        // grain value beats a bar that falls as the tone darkens (one plain fetch)
        ivec2 cell = ivec2(int(floor(along / (4.0 * uHatchSpacing))) * 7 + i * 131, int(floor(across)) * 13 + i * 57);
        float r = texelFetch(uNoise, cell & ivec2(int(NOISE_SIZE) - 1), 0).a;
        stroke *= step(uHatchJitter * 0.55 * (1.0 - dark), r);
        cover = max(cover, stroke);
    }
    return cover;
}
