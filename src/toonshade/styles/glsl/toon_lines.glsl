// Ink lines from the G-buffer (toon_pack.glsl), drawn in the composite pass.
// A pixel is covered when a discontinuity lies within the line's half width:
// every integer offset o with |o| < half + 1 is tested, as the pair +o / -o
// around the pixel. The nearest |o| that sees an edge gives the pixel's
// distance to it, and so an anti-aliased coverage clamp(half + 1 - |o|, 0, 1)
// (edges lie between pixel centres): a line `width` pixels wide, centred on
// the edge, the same at every image size.
//   DEPTH_EDGES  the second difference of 1/depth across the pair, relative
//                to the largest 1/depth of the three (zero on any plane)
//   CREASES      the angle between the centre's face normal and a neighbour's
//   ID_EDGES     the material id of the centre differs from a neighbour's
// LINE_REACH (a #define, so the loops unroll) is the largest |o| component.
uniform sampler2D uGeom;
uniform float uLineHalf;           // half width, target pixels
uniform float uDepthThreshold;     // relative second difference of 1/depth
uniform float uCreaseCos;          // cos of the crease angle

bool toon_is_edge(vec4 c, vec4 a, vec4 b) {
    bool hit = false;
#ifdef DEPTH_EDGES
    float m = max(max(a.z, b.z), c.z);
    hit = hit || abs(a.z + b.z - 2.0 * c.z) > uDepthThreshold * m;
#endif
#if defined(CREASES) || defined(ID_EDGES)
    if (c.z > 0.0) {
#ifdef CREASES
        vec3 nc = toon_face_normal(c.w);
        if (a.z > 0.0) hit = hit || dot(nc, toon_face_normal(a.w)) < uCreaseCos;
        if (b.z > 0.0) hit = hit || dot(nc, toon_face_normal(b.w)) < uCreaseCos;
#endif
#ifdef ID_EDGES
        int ic = toon_face_id(c.w);
        hit = hit || (a.z > 0.0 && toon_face_id(a.w) != ic) || (b.z > 0.0 && toon_face_id(b.w) != ic);
#endif
    }
#endif
    return hit;
}

// coverage 0..1 of the lines at pixel p (target pixels), for a half width `half`
float toon_line_coverage(ivec2 p, float half_width) {
    ivec2 last = textureSize(uGeom, 0) - 1;
    vec4 c = texelFetch(uGeom, clamp(p, ivec2(0), last), 0);
    float lim = (half_width + 1.0) * (half_width + 1.0);
    float best = lim;
    for (int y = 0; y <= LINE_REACH; y++) {
        for (int x = -LINE_REACH; x <= LINE_REACH; x++) {
            if (y == 0 && x <= 0) continue;           // each pair once
            float l2 = float(x * x + y * y);
            if (l2 >= best) continue;                 // a nearer edge is known
            ivec2 o = ivec2(x, y);
            vec4 a = texelFetch(uGeom, clamp(p + o, ivec2(0), last), 0);
            vec4 b = texelFetch(uGeom, clamp(p - o, ivec2(0), last), 0);
            if (toon_is_edge(c, a, b)) best = l2;
        }
    }
    return clamp(half_width + 1.0 - sqrt(best), 0.0, 1.0);
}
