// G-buffer packing of toonshade's own styles (see styles/toon_pipeline.py):
//   gColor  RGBA8    base colour rgb, alpha 1 where geometry was drawn
//   gGeom   RGBA32F  octahedral view-space normal (xy), 1/depth (z), material id + 1 (w);
//                    all zero on the background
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
