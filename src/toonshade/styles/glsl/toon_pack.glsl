// The line G-buffer of toonshade's own styles: one RGBA8 texel per pixel, so
// that a neighbour's line data is one cheap texel fetch, and cheap to decode
// (see toon_lines.glsl; on a software rasteriser decoding costs more than
// fetching, and llvmpipe fetches RGBA8 much faster than float formats):
//   r, g  1/z, 16 bits fixed point from 0 (no geometry) to 1/near
//   b, a  the face (geometric) normal's view-space x and y (z >= 0 is
//         implied: faces are turned towards the viewer): with LINE_IDS
//         6 bits each and the material id modulo 16, 2 bits in each;
//         without (the mesh has one material, or no material lines), 8 bits
//         each, used as they come (no decoding at all)
// Creases are found on the face normal, so meshes whose vertex normals are
// smoothed over their sharp edges still get their crease lines. Depth edges
// are judged on 1/z, which is affine in screen space on any plane: its second
// difference is zero at every viewing angle (no false edges at grazing angles).
uniform float uNear;               // the camera's near plane distance

vec4 toon_pack_lines(float z, vec3 face_normal, int material) {
#ifdef LINE_IDS
    int d = clamp(int(uNear / max(z, uNear) * 65535.0 + 0.5), 1, 65535);
    ivec2 q = ivec2(clamp(face_normal.xy * 0.5 + 0.5, 0.0, 1.0) * 63.0 + 0.5);
    int m = material & 15;
    return vec4(float(d >> 8), float(d & 255), float((q.x << 2) | (m >> 2)), float((q.y << 2) | (m & 3))) / 255.0;
#else
    // float arithmetic only (exact: integers below 2^24); on llvmpipe the
    // int conversions and shifts cost more (measured: 0.06x diffuse)
    float d = clamp(floor(uNear / max(z, uNear) * 65535.0 + 0.5), 1.0, 65535.0);
    float hi = floor(d * (1.0 / 256.0));
    return vec4(vec2(hi, d - 256.0 * hi) / 255.0, face_normal.xy * 0.5 + 0.5);
#endif
}

// 1/z x near of a texel (0 on the background)
float toon_inverse_depth(vec4 t) {
    return dot(t.rg, vec2(65280.0 / 65535.0, 255.0 / 65535.0));
}

// the normal codes (xy) of a texel: 6-bit integers with LINE_IDS (the id
// bits are 255 * t.ba - 4 * codes), else the 8-bit values as stored (0..1)
vec2 toon_normal_codes(vec4 t) {
#ifdef LINE_IDS
    return floor(t.ba * 63.75 + 0.1);
#else
    return t.ba;
#endif
}
