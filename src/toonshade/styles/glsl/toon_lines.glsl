// Ink lines from the G-buffer (toon_pack.glsl), drawn in the composite pass.
// A pixel is covered when a discontinuity lies within the line's half width:
// every integer offset o with |o| < half + 1 is tested, as the pair +o / -o
// around the pixel. The nearest |o| that sees an edge gives the pixel's
// distance to it, and so an anti-aliased coverage clamp(half + 1 - |o|, 0, 1)
// (edges lie between pixel centres), times the edge's strength: a line
// `width` pixels wide, centred on the edge, the same at every image size.
//   DEPTH_EDGES  the second difference of 1/depth across the pair, relative
//                to the centre's 1/depth (zero on any plane; on the background
//                any geometry in the pair is an edge)
//   CREASES      the second difference of the face normals' screen-plane (x, y)
//                components, in code units (uInvCreaseCodes): a kink in the
//                surface; zero on a sphere, whose normal.xy is affine in screen x, y
//                (faces nearly edge-on weigh less, but they lie at silhouettes)
//   ID_EDGES     the material id of the centre differs from a neighbour's
//                (only for meshes with more than one material: LINE_IDS)
// LINE_REACH (a #define, so the loops unroll) is the largest |o| component,
// LINE_LIMIT the bound on |o|^2 and LINE_PAIRS the number of pairs within it.
// The parameters (uLineHalf, uDepthThreshold, uInvCreaseCodes, uLineColor, ...)
// are the table toon_pipeline.LINES: uniforms, or compile-time constants in
// the constants build (on llvmpipe a uniform costs more than a literal, see toon_tone.glsl).
#include "toon_lines.params.glsl"
uniform sampler2D uGeom;

// How strongly the pair a = c + o, b = c - o sees an edge, 0..1 (wc: the
// centre's inverse depth): 0 up to a source's threshold, 1 from 1.5 times
// it, so an edge that hovers about the threshold fades instead of breaking
// into dots. Branch-free.
float toon_edge(vec4 c, float wc, float inv_threshold, vec4 a, vec4 b) {
    float wa = toon_inverse_depth(a), wb = toon_inverse_depth(b);
    float e = 0.0;
#ifdef DEPTH_EDGES
    e = abs(wa + wb - 2.0 * wc) * inv_threshold;
#endif
#if defined(CREASES) || defined(ID_EDGES)
    vec2 qc = toon_normal_codes(c), qa = toon_normal_codes(a), qb = toon_normal_codes(b);
    // both pixels on the model: 1, else 0
    float ga = step(1e-6, min(wc, wa)), gb = step(1e-6, min(wc, wb));
#ifdef CREASES
    vec2 k = qa + qb - 2.0 * qc;
    e = max(e, ga * gb * dot(k, k) * uInvCreaseCodes);
#endif
#ifdef ID_EDGES
    vec2 ic = c.ba * 255.0 - 4.0 * qc;
    vec2 da = abs(a.ba * 255.0 - 4.0 * qa - ic), db = abs(b.ba * 255.0 - 4.0 * qb - ic);
    e = max(e, 2.0 * step(0.5, max(ga * (da.x + da.y), gb * (db.x + db.y))));
#endif
#endif
    return clamp(2.0 * e - 2.0, 0.0, 1.0);
}

// texel q of the G-buffer; CLAMP_FETCH (when the pass reaches the image's
// border) clamps q into the image
#ifdef CLAMP_FETCH
#define TOON_FETCH(q) texelFetch(uGeom, clamp(q, ivec2(0), textureSize(uGeom, 0) - 1), 0)
#else
#define TOON_FETCH(q) texelFetch(uGeom, q, 0)
#endif

#ifdef QUAD_FETCH
// The partner of this pixel in its 2x2 quad, along x and along y: +1 when
// this pixel is the first of its pair (derivatives are second - first), -1
// when it is the second, found from the derivative of the coordinate's
// parity (so it holds however the quads are aligned); and the direction, in
// pixels, from this pixel away from its partner.
void toon_quad(out vec2 sigma, out ivec2 outward) {
    vec2 f = gl_FragCoord.xy;
    vec2 parity = floor(f) - 2.0 * floor(f * 0.5);                   // 0 or 1 (floats: cheaper than int & on llvmpipe)
    vec2 step_ = vec2(TOON_DDX(f.x), TOON_DDY(f.y));                  // second - first, +-1
    sigma = -vec2(TOON_DDX(parity.x), TOON_DDY(parity.y)) * (2.0 * parity - 1.0);
    outward = ivec2(-sigma * step_);
}
#endif

// coverage 0..1 of the lines at pixel p (target pixels), for a half width `half_width`
float toon_line_coverage(ivec2 p, float half_width) {
#ifdef QUAD_FETCH
    // The 3x3 neighbourhood (LINE_REACH 1) from four fetches: each pixel of a
    // 2x2 quad fetches its own texel and the three beyond it, away from the
    // quad, and takes the other five from its quad partners through fine
    // derivatives (X_partner = X + sigma dX), so the quad reads its 4x4 block
    // once instead of 36 texels. p must step by one pixel across the quad
    // (a wobble moves whole quads).
    vec2 sg;
    ivec2 o;
    toon_quad(sg, o);
    vec4 c = TOON_FETCH(p);
    vec4 h = TOON_FETCH(p + ivec2(o.x, 0));
    vec4 v = TOON_FETCH(p + ivec2(0, o.y));
    vec4 d = TOON_FETCH(p + o);
    // only background in the quad's 4x4 block: no line (the same answer for
    // the whole quad, so the derivatives below stay defined; llvmpipe skips
    // blocks where every lane leaves)
    float own = c.r + c.g + h.r + h.g + v.r + v.g + d.r + d.g;
    float row = own + (own + sg.x * TOON_DDX(own));
    if (row + (row + sg.y * TOON_DDY(row)) == 0.0) return 0.0;
    vec4 ch = c + sg.x * TOON_DDX(c);       // p - (o.x, 0)
    vec4 vh = v + sg.x * TOON_DDX(v);       // p + (-o.x, o.y)
    vec4 cv = c + sg.y * TOON_DDY(c);       // p - (0, o.y)
    vec4 hv = h + sg.y * TOON_DDY(h);       // p + (o.x, -o.y)
    vec4 chv = ch + sg.y * TOON_DDY(ch);    // p - o
    float wc = toon_inverse_depth(c);
    float inv_threshold = 1.0 / (uDepthThreshold * max(wc, 1e-7));
    float diagonal = clamp(half_width + 1.0 - sqrt(2.0), 0.0, 1.0);
    float cover = max(clamp(half_width, 0.0, 1.0) * max(toon_edge(c, wc, inv_threshold, h, ch),
                                                         toon_edge(c, wc, inv_threshold, v, cv)),
                      diagonal * max(toon_edge(c, wc, inv_threshold, d, chv),
                                     toon_edge(c, wc, inv_threshold, vh, hv)));
    return cover;
#else
    vec4 c = TOON_FETCH(p);
    float wc = toon_inverse_depth(c);
    float cover = 0.0;
    float inv_threshold = 1.0 / (uDepthThreshold * max(wc, 1e-7));
    vec4 a[LINE_PAIRS], b[LINE_PAIRS];
    float l2[LINE_PAIRS];
    float any_geometry = c.r + c.g;
    int n = 0;
    for (int y = 0; y <= LINE_REACH; y++) {
        for (int x = -LINE_REACH; x <= LINE_REACH; x++) {
            if ((y == 0 && x <= 0) || x * x + y * y >= LINE_LIMIT) continue;   // each pair once, inside the disc
            ivec2 o = ivec2(x, y);
            a[n] = TOON_FETCH(p + o);
            b[n] = TOON_FETCH(p - o);
            l2[n] = float(x * x + y * y);
            any_geometry += a[n].r + a[n].g + b[n].r + b[n].g;
            n++;
        }
    }
    // only background around: no line (a coherent branch, skipped block-wise)
    if (any_geometry == 0.0) return 0.0;
    for (int i = 0; i < LINE_PAIRS; i++) {
        float near = clamp(half_width + 1.0 - sqrt(l2[i]), 0.0, 1.0);   // 0 beyond the half width
        cover = max(cover, near * toon_edge(c, wc, inv_threshold, a[i], b[i]));
    }
    return cover;
#endif
}
