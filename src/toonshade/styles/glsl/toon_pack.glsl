// G-buffer packing of toonshade's own styles (see styles/toon_pipeline.py):
//   gColor  RGBA8    base colour rgb, alpha 1 where geometry was drawn
//   gGeom   RGBA32F  octahedral view-space shading normal (xy), 1/depth (z), and in w
//                    an exact integer: the face (geometric) normal, octahedral 2 x 10 bits,
//                    and the material id modulo 16 (4 bits); all zero on the background.
// Creases are found on the face normal, so meshes whose vertex normals are
// smoothed over their sharp edges still get their crease lines.
// 1/depth (reciprocal linear view depth) is affine in screen space on a plane,
// so its second difference is zero on any plane at any angle: depth edges
// are judged on it, relative to it (no grazing-angle or quantisation edges).

vec2 toon_oct_wrap(vec2 v) {
    return (1.0 - abs(v.yx)) * vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0);
}

vec2 toon_oct_encode(vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    return n.z >= 0.0 ? n.xy : toon_oct_wrap(n.xy);
}

vec3 toon_oct_decode(vec2 e) {
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    float t = clamp(-n.z, 0.0, 1.0);
    n.xy += vec2(n.x >= 0.0 ? -t : t, n.y >= 0.0 ? -t : t);
    return normalize(n);
}

// face normal (unit, view space) and material id -> the integer code of gGeom.w
float toon_pack_face(vec3 n, int material) {
    vec2 e = clamp(toon_oct_encode(n) * 0.5 + 0.5, 0.0, 1.0);
    int qx = int(e.x * 1023.0 + 0.5), qy = int(e.y * 1023.0 + 0.5);
    return float(((material & 15) << 20) | (qx << 10) | qy);
}

vec3 toon_face_normal(float code) {
    int c = int(code);
    return toon_oct_decode(vec2(float((c >> 10) & 1023), float(c & 1023)) / 1023.0 * 2.0 - 1.0);
}

int toon_face_id(float code) {
    return int(code) >> 20;
}
