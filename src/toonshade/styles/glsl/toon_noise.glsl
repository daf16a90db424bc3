// Seeded noise from one tiling RGBA8 texture made in Python (toon_pipeline.noise_image):
//   r, g, b  smooth noise (feature size NOISE_FEATURE texels), for wobble and pressure
//   a        fine grain (about one texel), for pencil and paper
// Sampled in output pixels, so patterns keep their size under supersampling and
// stay put from frame to frame (a turntable's lines do not flicker).
uniform sampler2D uNoise;          // repeat, linear
uniform float uPixelScale;         // target pixels per output pixel (the ssaa factor)

#define NOISE_SIZE 256.0
#define NOISE_FEATURE 16.0

// smooth noise in -1..1, features about `wavelength` output pixels apart
vec3 toon_smooth_noise(vec2 target_px, float wavelength) {
    vec2 uv = target_px / uPixelScale / (wavelength * NOISE_SIZE / NOISE_FEATURE);
    return texture(uNoise, uv).rgb * 2.0 - 1.0;
}

// grain in 0..1 at `scale` output pixels per grain (nearest texel: one plain fetch)
float toon_grain(vec2 target_px, float scale) {
    ivec2 t = ivec2(floor(target_px / (uPixelScale * scale)));
    return texelFetch(uNoise, t & ivec2(int(NOISE_SIZE) - 1), 0).a;
}
