/* The wavefront path tracer's pieces (kernels/integrators/path_wavefront.cl, and the probe
 * kernels/tests/wavefront_probe.cl): the queue layouts' accessors and the diffuse-only shade
 * in scalars. Needs the -D WF_* layout values of mltcl/device/kernel_args.py WF_LAYOUTS
 * (WF_STATE_WORDS, WF_SHADOW_WORDS, WF_HIT_WORDS, WF_S_* / WF_SH_* / WF_H_*), WF_AOS (0: word
 * w of path i at w * n + i, 1: at i * WORDS + w) and WF_CDF_STEPS (>= log2 n_lights); the
 * accessors WF_ST / WF_SH / WF_HT read the buffers st, sh, hits at path i of n. The scene's
 * kinds the shade covers besides triangles and `diffuse`: WF_SPHERES 1 where it has spheres
 * (none moving, none a light), WF_CONDUCTOR 1 where a material is the smooth `conductor`
 * (its specular_reflectance not a texture), WF_DIELECTRIC 1 where one is the smooth
 * `dielectric` (likewise); all chosen by mltcl/integrators/wavefront.py. */
#ifndef MLT_PATH_WAVEFRONT_H
#define MLT_PATH_WAVEFRONT_H

#if WF_AOS
#define WF_AT(words, w, i, n) ((size_t)(i) * (words) + (w))
#else
#define WF_AT(words, w, i, n) ((size_t)(w) * (n) + (i))
#endif
#define WF_ST(w) st[WF_AT(WF_STATE_WORDS, (w), i, n)]
#define WF_SH(w) sh[WF_AT(WF_SHADOW_WORDS, (w), i, n)]
#define WF_HT(w) hits[WF_AT(WF_HIT_WORDS, (w), i, n)]
#define WF_ST3(w) ((float3)(WF_ST(w), WF_ST((w) + 1), WF_ST((w) + 2)))
#define WF_SET3(w, v) do { float3 v_ = (v); WF_ST(w) = v_.x; WF_ST((w) + 1) = v_.y; WF_ST((w) + 2) = v_.z; } while (0)
#define WF_SHSET3(w, v) do { float3 v_ = (v); WF_SH(w) = v_.x; WF_SH((w) + 1) = v_.y; WF_SH((w) + 2) = v_.z; } while (0)

/* sample_cdf's pick of a light by u_sel as a bisection in a fixed WF_CDF_STEPS (>= log2
 * n_lights) steps, each a no-op once the interval is one light (unrolled: no loop left) */
MLT_HOT_INLINE uint wf_light_pick(const SceneData* sc, float u_sel)
{
    uint lo = 0u, hi = sc->n_lights;
#pragma unroll
    for (uint k = 0u; k < WF_CDF_STEPS; ++k) {
        uint mid = (lo + hi) >> 1;
        int step = hi - lo > 1u;
        int right = sc->light_cdf[mid] <= u_sel;
        lo = step && right ? mid : lo;
        hi = step && !right ? mid : hi;
    }
    return lo;
}


/* The diffuse-only shade written for a work-item vectoriser: every value a scalar (V3 is a
 * struct of three floats, split into scalars by the compiler, where float3 stays an LLVM
 * vector), no loop, every load unconditional at a valid index (a miss or a surface without
 * a light reads primitive or light 0, the value then discarded by a select). The same
 * arithmetic, operation for operation, as wf_shade_one with WF_DIFFUSE 1 (surface_at,
 * light_sample, area_pdf_w, diffuse_eval / diffuse_sample, pss_get_n, ray_offset,
 * shadow_tmax, frame_from_normal, tri_shading_normal written out): the same results, for
 * triangles without motion or normal maps, diffuse without textures, lit by triangle area
 * lights; with WF_SPHERES, surface_at's sphere branch (without uv: no texture reads it) and
 * with WF_CONDUCTOR, conductor_sample and with WF_DIELECTRIC, dielectric_sample (deltas: no
 * light sample) as selects beside them. */
/* 20 bytes: returned through memory, which the compiler turns into scalars; a 12- or
 * 16-byte struct is returned as { <2 x float>, float } (the x86-64 ABI), a vector type the
 * loop vectoriser refuses ("instruction return type cannot be vectorized") */
typedef struct { float x, y, z, pad_[2]; } V3;
MLT_HOT_INLINE V3 v3(float x, float y, float z)
{
    V3 r;
    r.x = x; r.y = y; r.z = z; r.pad_[0] = 0.0f; r.pad_[1] = 0.0f;
    return r;
}
MLT_HOT_INLINE V3 v3_g(__global const float* q) { return v3(q[0], q[1], q[2]); }
MLT_HOT_INLINE V3 v3_sub(V3 a, V3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
MLT_HOT_INLINE V3 v3_mul(V3 a, float k) { return v3(a.x * k, a.y * k, a.z * k); }
MLT_HOT_INLINE V3 v3_sel(int c, V3 a, V3 b) { return v3(c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z); }
MLT_HOT_INLINE float v3_dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
MLT_HOT_INLINE V3 v3_cross(V3 a, V3 b) { return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }
MLT_HOT_INLINE V3 v3_normalize(V3 a) { return v3_mul(a, 1.0f / mlt_sqrt(v3_dot(a, a))); }
MLT_HOT_INLINE float v3_max(V3 a) { return mlt_fmax(a.x, mlt_fmax(a.y, a.z)); }
MLT_HOT_INLINE float v3_absmax(V3 a) { return mlt_fmax(mlt_fabs(a.x), mlt_fmax(mlt_fabs(a.y), mlt_fabs(a.z))); }
MLT_HOT_INLINE V3 v3_bary(float b0, V3 p0, float b1, V3 p1, float b2, V3 p2)
{
    return v3(b0 * p0.x + b1 * p1.x + b2 * p2.x, b0 * p0.y + b1 * p1.y + b2 * p2.y, b0 * p0.z + b1 * p1.z + b2 * p2.z);
}
typedef struct { V3 s, t, n; } F3;
MLT_HOT_INLINE F3 f3_from(V3 n)
{
    F3 f;
    float sign = mlt_copysign(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    f.s = v3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    f.t = v3(b, sign + n.y * n.y * a, -n.y);
    f.n = n;
    return f;
}
MLT_HOT_INLINE V3 f3_local(F3 f, V3 v) { return v3(v3_dot(v, f.s), v3_dot(v, f.t), v3_dot(v, f.n)); }
MLT_HOT_INLINE V3 f3_world(F3 f, V3 v)
{
    return v3(f.s.x * v.x + f.t.x * v.y + f.n.x * v.z, f.s.y * v.x + f.t.y * v.y + f.n.y * v.z,
              f.s.z * v.x + f.t.z * v.y + f.n.z * v.z);
}
MLT_HOT_INLINE V3 v3_offset(V3 p, V3 ng, V3 dir)
{
    float eps = MLT_EPS_RAY * mlt_fmax(1.0f, v3_absmax(p));
    float e = v3_dot(ng, dir) >= 0.0f ? eps : -eps;
    return v3(p.x + ng.x * e, p.y + ng.y * e, p.z + ng.z * e);
}
/* one group of rng_float4_x4: coordinates 4 g .. 4 g + 3 into o[0..3] (four scalars, not a
 * struct: one of floats would be promoted to a <4 x float>, which the vectoriser refuses) */
MLT_HOT_INLINE void wf_rng_group(uint key, uint stream, uint index, uint g, float* o0, float* o1, float* o2,
                                 float* o3)
{
    uint x = key, y = stream, z = index, w = g | 0x80000000u;
    x = x * 1664525u + 1013904223u; y = y * 1664525u + 1013904223u;
    z = z * 1664525u + 1013904223u; w = w * 1664525u + 1013904223u;
    x += y * w; y += z * x; z += x * y; w += y * z;
    x ^= x >> 16u; y ^= y >> 16u; z ^= z >> 16u; w ^= w >> 16u;
    x += y * w; y += z * x; z += x * y; w += y * z;
    x ^= 0x9e3779b9u; y ^= 0x85ebca6bu; z ^= 0xc2b2ae35u; w ^= 0x27d4eb2fu;
    x = x * 1664525u + 1013904223u; y = y * 1664525u + 1013904223u;
    z = z * 1664525u + 1013904223u; w = w * 1664525u + 1013904223u;
    x += y * w; y += z * x; z += x * y; w += y * z;
    x ^= x >> 16u; y ^= y >> 16u; z ^= z >> 16u; w ^= w >> 16u;
    x += y * w; y += z * x; z += x * y; w += y * z;
    *o0 = (float)(x >> 8u) * 0x1p-24f; *o1 = (float)(y >> 8u) * 0x1p-24f;
    *o2 = (float)(z >> 8u) * 0x1p-24f; *o3 = (float)(w >> 8u) * 0x1p-24f;
}
/* coordinate k (0 .. 11) of h[0..11], by the bits of k (compares with constants become a
 * switch, which the vectoriser refuses) */
#define WF_SEL4(c, a, b, d, e) (((c) & 2u) ? (((c) & 1u) ? (e) : (d)) : (((c) & 1u) ? (b) : (a)))
#define WF_PICK(k) ((k) < 4u ? WF_SEL4((k), h0, h1, h2, h3) : (k) < 8u ? WF_SEL4((k) - 4u, h4, h5, h6, h7) \
                    : WF_SEL4((k) - 8u, h8, h9, h10, h11))
/* (sin a, cos a) of mlt_sincos_quarter as two scalars */
MLT_HOT_INLINE void wf_sincos_q(float a, float* s, float* c)
{
    float a2 = a * a;
    *s = a * (1.0f + a2 * (-1.0f / 6.0f + a2 * (1.0f / 120.0f + a2 * (-1.0f / 5040.0f + a2 * (1.0f / 362880.0f)))));
    *c = 1.0f + a2 * (-0.5f + a2 * (1.0f / 24.0f + a2 * (-1.0f / 720.0f + a2 * (1.0f / 40320.0f
         + a2 * (-1.0f / 3628800.0f)))));
}
/* tri_shading_normal: the interpolated vertex normal where the triangle has them */
MLT_HOT_INLINE V3 wf_tri_ns(const SceneData* sc, uint tri, float b1, float b2, V3 ng)
{
    uint i0 = sc->tri_vidx[3u * tri], i1 = sc->tri_vidx[3u * tri + 1u], i2 = sc->tri_vidx[3u * tri + 2u];
    V3 nn = v3_bary(1.0f - b1 - b2, v3_g(sc->normals + 3u * i0), b1, v3_g(sc->normals + 3u * i1), b2,
                    v3_g(sc->normals + 3u * i2));
    float len = mlt_sqrt(v3_dot(nn, nn));
    int use = (sc->tri_info[tri].flags & MLT_TRI_HAS_NORMALS) && len > 0.0f;
    return v3_sel(use, v3(nn.x / len, nn.y / len, nn.z / len), ng);
}
/* area_pdf_w of a triangle light with vertices p0 p1 p2 and selection pmf */
MLT_HOT_INLINE float wf_tri_pdf(float pmf, V3 p0, V3 p1, V3 p2, V3 p, V3 p_l, V3 n_l)
{
    float area = 0.5f * mlt_sqrt(v3_dot(v3_cross(v3_sub(p1, p0), v3_sub(p2, p0)), v3_cross(v3_sub(p1, p0), v3_sub(p2, p0))));
    V3 d = v3_sub(p_l, p);
    float d2 = v3_dot(d, d);
    float cos_l = mlt_fabs(v3_dot(n_l, d)) / mlt_sqrt(d2);
    return cos_l <= 0.0f || area <= 0.0f ? 0.0f : pmf * d2 / (area * cos_l);
}

/* fresnel_conductor of the three channels one after the other: each channel's cosine
 * (|ci| <= 1) passes through min(ci, 2 + r) with the previous channel's term r (>= 0, or NaN,
 * which fmin drops): ci itself, but the channels depend on each other, so that the SLP
 * vectoriser cannot pack them into <2 x float> operations, which the work-item loop
 * vectoriser refuses ("instruction return type cannot be vectorized": the shade then runs
 * scalar, 2.5x slower; ci + 0 r is folded away) */
MLT_HOT_INLINE V3 wf_fresnel_conductor(float ci, __global const Material* m)
{
    float r0 = fresnel_conductor1(ci, m->eta[0], m->k[0]);
    float r1 = fresnel_conductor1(mlt_fmin(ci, 2.0f + r0), m->eta[1], m->k[1]);
    float r2 = fresnel_conductor1(mlt_fmin(ci, 2.0f + r1), m->eta[2], m->k[2]);
    return v3(r0, r1, r2);
}

MLT_HOT_INLINE void wf_shade_scalar(const SceneData* sc, __global float* st, __global const float* hits,
                                    __global float* sh, __global uint* alive, uint i, uint n, uint depth, uint key,
                                    uint max_depth, uint rr_depth)
{
    V3 ro = v3(WF_ST(WF_S_O), WF_ST(WF_S_O + 1), WF_ST(WF_S_O + 2));
    V3 rd = v3(WF_ST(WF_S_D), WF_ST(WF_S_D + 1), WF_ST(WF_S_D + 2));
    float time = WF_ST(WF_S_TIME), tmin = WF_ST(WF_S_TMIN), tmax = WF_ST(WF_S_TMAX);
    V3 beta = v3(WF_ST(WF_S_BETA), WF_ST(WF_S_BETA + 1), WF_ST(WF_S_BETA + 2));
    V3 L = v3(WF_ST(WF_S_L), WF_ST(WF_S_L + 1), WF_ST(WF_S_L + 2));
    V3 prev_p = v3(WF_ST(WF_S_PREV_P), WF_ST(WF_S_PREV_P + 1), WF_ST(WF_S_PREV_P + 2));
    float eta = WF_ST(WF_S_ETA), prev_pdf_w = WF_ST(WF_S_PREV_PDF);
    int prev_delta = WF_ST(WF_S_PREV_DELTA) != 0.0f;
    uint prim = as_uint(WF_HT(WF_H_PRIM));
    float b1 = WF_HT(WF_H_B1), b2 = WF_HT(WF_H_B2), b0 = 1.0f - b1 - b2;
    int hit = prim != NULL_INDEX;
#if WF_SPHERES
    int on_sphere = hit && prim >= sc->n_tris;
    uint tri = hit && !on_sphere ? prim : 0u;
#else
    uint tri = hit ? prim : 0u;
#endif
    /* surface_at (a triangle) */
    __global const float* q = sc->pos0 + 9u * tri;
    V3 p0 = v3_g(q), p1 = v3_g(q + 3), p2 = v3_g(q + 6);
    V3 sp = v3_bary(b0, p0, b1, p1, b2, p2);
    V3 ng = v3_normalize(v3_cross(v3_sub(p1, p0), v3_sub(p2, p0)));
    V3 ns = wf_tri_ns(sc, tri, b1, b2, ng);
    uint mat = sc->tri_info[tri].material, light = sc->tri_info[tri].light;
#if WF_SPHERES
    /* surface_at (a sphere): the hit reprojected onto it, the normal outward (or flipped) */
    __global const Sphere* sph = &sc->spheres[on_sphere ? prim - sc->n_tris : 0u];
    float th = WF_HT(WF_H_T), rad = sph->radius;
    V3 cen = v3_g(sph->center);
    V3 sn = v3_normalize(v3_sub(v3(ro.x + rd.x * th, ro.y + rd.y * th, ro.z + rd.z * th), cen));
    V3 sng = v3_sel((sph->flags & MLT_SPHERE_FLIP) != 0u, v3(-sn.x, -sn.y, -sn.z), sn);
    sp = v3_sel(on_sphere, v3(cen.x + sn.x * rad, cen.y + sn.y * rad, cen.z + sn.z * rad), sp);
    ng = v3_sel(on_sphere, sng, ng);
    ns = v3_sel(on_sphere, sng, ns);
    mat = on_sphere ? sph->material : mat;
    light = on_sphere ? sph->light : light;
#endif
    F3 fr = f3_from(ns);
    V3 wi_w = v3(-rd.x, -rd.y, -rd.z);
    /* emission of a light hit, MIS against the light sample from prev_p */
    uint el = light != NULL_INDEX ? light : 0u;
    V3 rad_e = v3_g(sc->lights[el].radiance);
    V3 Le = v3_dot(ns, wi_w) > 0.0f ? rad_e : v3(0.0f, 0.0f, 0.0f);
    int emit = hit && light != NULL_INDEX && !(depth == 0u && sc->cam->hide_emitters) && v3_max(Le) > 0.0f;
    __global const float* qe = sc->pos0 + 9u * sc->lights[el].prim;
    float pmf_e = sc->light_cdf[el + 1u] - sc->light_cdf[el];
    float pdf_e = wf_tri_pdf(pmf_e, v3_g(qe), v3_g(qe + 3), v3_g(qe + 6), prev_p, sp, ng);
    float w_e = prev_delta ? 1.0f : mis_balance(prev_pdf_w, pdf_e);
    if (emit) L = v3(L.x + beta.x * Le.x * w_e, L.y + beta.y * Le.y * w_e, L.z + beta.z * Le.z * w_e);
    int go = hit && depth + 1u < max_depth;
    /* pss_get_n: the 7 coordinates of this vertex from the three groups they lie in */
    Pss ps_ = pss_independent(key, as_uint(WF_ST(WF_S_PIXEL)), as_uint(WF_ST(WF_S_SAMPLE)));
    uint dim0 = PSS_VERTEX_BASE + PSS_VERTEX_DIMS * depth, g0 = dim0 >> 2, r = dim0 - 4u * g0;
    float h0, h1, h2, h3, h4, h5, h6, h7, h8, h9, h10, h11;
    wf_rng_group(ps_.key, ps_.stream, ps_.index, g0, &h0, &h1, &h2, &h3);
    wf_rng_group(ps_.key, ps_.stream, ps_.index, g0 + 1u, &h4, &h5, &h6, &h7);
    wf_rng_group(ps_.key, ps_.stream, ps_.index, g0 + 2u, &h8, &h9, &h10, &h11);
    float u_sel = WF_PICK(r + PSS_V_LIGHT_SEL), u_lu = WF_PICK(r + PSS_V_LIGHT_U), u_lv = WF_PICK(r + PSS_V_LIGHT_V);
    float u_bu = WF_PICK(r + PSS_V_BSDF_U), u_bv = WF_PICK(r + PSS_V_BSDF_V), u_rr = WF_PICK(r + PSS_V_RR);
    V3 c0 = v3_g(sc->materials[mat].c0);
    V3 wi = f3_local(fr, wi_w);
    /* light_sample: the pick, a point on the triangle */
    uint lo = wf_light_pick(sc, u_sel);
    float pmf = sc->light_cdf[lo + 1u] - sc->light_cdf[lo];
    uint lprim = sc->lights[lo].prim;
    __global const float* ql = sc->pos0 + 9u * lprim;
    V3 l0 = v3_g(ql), l1 = v3_g(ql + 3), l2 = v3_g(ql + 6);
    float su = mlt_sqrt(u_lu), bx = 1.0f - su, by = u_lv * su;
    V3 p_l = v3_bary(1.0f - bx - by, l0, bx, l1, by, l2);
    V3 n_l = v3_normalize(v3_cross(v3_sub(l1, l0), v3_sub(l2, l0)));
    V3 ns_l = wf_tri_ns(sc, lprim, bx, by, n_l);
    V3 dl = v3_sub(p_l, sp);
    float d2 = v3_dot(dl, dl), dist = mlt_sqrt(d2);
    V3 dir = v3(dl.x / dist, dl.y / dist, dl.z / dist);
    V3 rad_l = v3_g(sc->lights[lo].radiance);
    V3 Li = v3_dot(ns_l, v3(-dir.x, -dir.y, -dir.z)) > 0.0f ? rad_l : v3(0.0f, 0.0f, 0.0f);
    float pdf_l = wf_tri_pdf(pmf, l0, l1, l2, sp, p_l, n_l);
    int ls_ok = pmf > 0.0f && d2 > 0.0f && pdf_l > 0.0f && v3_max(Li) > 0.0f;
    /* diffuse_eval toward the light */
    V3 wo_l = f3_local(fr, dir);
    int front = wi.z > 0.0f && wo_l.z > 0.0f;
    float bsdf_pdf = front && wo_l.z > 0.0f ? wo_l.z * MLT_INV_PI : 0.0f;
    V3 f = front ? v3_mul(c0, MLT_INV_PI * wo_l.z) : v3(0.0f, 0.0f, 0.0f);
    int delta = 0;
#if WF_CONDUCTOR || WF_DIELECTRIC
    __global const Material* mt = &sc->materials[mat];
#endif
#if WF_CONDUCTOR
    int is_cond = mt->type == MLT_BSDF_CONDUCTOR;
    delta = delta || is_cond;
#endif
#if WF_DIELECTRIC
    int is_diel = mt->type == MLT_BSDF_DIELECTRIC;
    delta = delta || is_diel;
#endif
    int shadow = go && !delta && ls_ok && v3_max(f) > 0.0f;
    V3 sr_o = v3_offset(sp, ng, dir);
    V3 tgt = v3(sp.x + dir.x * dist, sp.y + dir.y * dist, sp.z + dir.z * dist);
    float sr_tmax = dist - 2.0f * (MLT_EPS_RAY * (mlt_fmax(1.0f, v3_absmax(sp)) + mlt_fmax(1.0f, v3_absmax(tgt))));
    float w_l = mis_balance(pdf_l, bsdf_pdf);
    V3 a = v3(beta.x * f.x * Li.x, beta.y * f.y * Li.y, beta.z * f.z * Li.z);
    float c = w_l / pdf_l;
    /* diffuse_sample: cosine hemisphere by the concentric disk */
    float x = 2.0f * u_bu - 1.0f, y = 2.0f * u_bv - 1.0f;
    int xbig = mlt_fabs(x) > mlt_fabs(y);
    float sq, cq;
    wf_sincos_q((MLT_PI / 4.0f) * (xbig ? y / x : x / y), &sq, &cq);
    float dx = xbig ? x * cq : y * sq, dy = xbig ? x * sq : y * cq;
    int origin = x == 0.0f && y == 0.0f;
    dx = origin ? 0.0f : dx; dy = origin ? 0.0f : dy;
    V3 wo = v3(dx, dy, safe_sqrt(1.0f - dx * dx - dy * dy));
    float bs_pdf = wo.z > 0.0f ? wo.z * MLT_INV_PI : 0.0f;
    V3 weight = c0;
    float bs_eta = 1.0f;
#if WF_CONDUCTOR || WF_DIELECTRIC
    V3 c1 = v3_g(mt->c1);
#endif
#if WF_CONDUCTOR
    /* conductor_sample: the mirror direction, weight fresnel_conductor * specular_reflectance */
    V3 fc = wf_fresnel_conductor(wi.z, mt);
    wo = v3_sel(is_cond, v3(-wi.x, -wi.y, wi.z), wo);
    bs_pdf = is_cond ? 1.0f : bs_pdf;
    weight = v3_sel(is_cond, v3(fc.x * c1.x, fc.y * c1.y, fc.z * c1.z), weight);
#endif
    int bs_ok = wi.z > 0.0f && bs_pdf > 0.0f;      /* diffuse, conductor */
#if WF_DIELECTRIC
    /* dielectric_sample: reflection with probability F (fresnel_dielectric), else refraction
     * with weight specular_transmittance eta_ti^2 */
    float u_lobe = WF_PICK(r + PSS_V_LOBE), ior = mt->ior;
    int outside = wi.z >= 0.0f;
    float rcp_eta = 1.0f / ior, eta_it = outside ? ior : rcp_eta, eta_ti = outside ? rcp_eta : ior;
    float ct_sqr = 1.0f - sqr(eta_ti) * (1.0f - sqr(wi.z));      /* sqr: the same roundings */
    float ci_d = mlt_fabs(wi.z), ct = safe_sqrt(ct_sqr);
    float a_s = (-eta_it * ct + ci_d) / (eta_it * ct + ci_d), a_p = (-eta_it * ci_d + ct) / (eta_it * ci_d + ct);
    float fr_d = ior == 1.0f ? 0.0f : ci_d == 0.0f ? 1.0f : 0.5f * (a_s * a_s + a_p * a_p);
    float cos_t = outside ? -ct : ct;
    int refl = u_lobe < fr_d;
    V3 c2 = v3_g(mt->c2);
    float t2 = eta_ti * eta_ti;
    V3 wd = v3_sel(refl, v3(-wi.x, -wi.y, wi.z), v3(-eta_ti * wi.x, -eta_ti * wi.y, cos_t));
    wo = v3_sel(is_diel, wd, wo);
    bs_pdf = is_diel ? (refl ? fr_d : 1.0f - fr_d) : bs_pdf;
    weight = v3_sel(is_diel, v3_sel(refl, c1, v3(c2.x * t2, c2.y * t2, c2.z * t2)), weight);
    bs_eta = is_diel && !refl ? eta_it : 1.0f;
    bs_ok = is_diel ? bs_pdf > 0.0f : bs_ok;
#endif
    bs_ok = bs_ok && v3_max(weight) > 0.0f;
    V3 wo_w = f3_world(fr, wo);
    V3 nbeta = v3(beta.x * weight.x, beta.y * weight.y, beta.z * weight.z);
    float beta_max = v3_max(nbeta);
    float neta = eta * bs_eta;
    float qrr = mlt_fmin(beta_max * neta * neta, 0.95f);
    int rr = depth + 1u >= rr_depth;
    int survive = !rr || u_rr < qrr;
    /* v3_sel, not ?: on V3 values (a branch and phis, which SLP packs into <2 x float>) */
    nbeta = v3_sel(rr, v3(nbeta.x / qrr, nbeta.y / qrr, nbeta.z / qrr), nbeta);
    int live = go && bs_ok && survive && beta_max > 0.0f;
    V3 nro = v3_offset(sp, ng, wo_w);
    WF_ST(WF_S_L) = L.x; WF_ST(WF_S_L + 1) = L.y; WF_ST(WF_S_L + 2) = L.z;
    alive[i] = (uint)live;
    if (live) {
        WF_ST(WF_S_O) = nro.x; WF_ST(WF_S_O + 1) = nro.y; WF_ST(WF_S_O + 2) = nro.z;
        WF_ST(WF_S_D) = wo_w.x; WF_ST(WF_S_D + 1) = wo_w.y; WF_ST(WF_S_D + 2) = wo_w.z;
        WF_ST(WF_S_TMIN) = 0.0f; WF_ST(WF_S_TMAX) = MLT_INF;
        WF_ST(WF_S_BETA) = nbeta.x; WF_ST(WF_S_BETA + 1) = nbeta.y; WF_ST(WF_S_BETA + 2) = nbeta.z;
        WF_ST(WF_S_PREV_P) = sp.x; WF_ST(WF_S_PREV_P + 1) = sp.y; WF_ST(WF_S_PREV_P + 2) = sp.z;
        WF_ST(WF_S_ETA) = neta; WF_ST(WF_S_PREV_PDF) = bs_pdf; WF_ST(WF_S_PREV_DELTA) = (float)delta;
    }
    (void)tmin; (void)tmax; (void)ro;
    V3 z3 = v3(0.0f, 0.0f, 0.0f);
    V3 so = v3_sel(shadow, sr_o, z3), sd = v3_sel(shadow, dir, z3), sa = v3_sel(shadow, a, z3);
    WF_SH(WF_SH_O) = so.x; WF_SH(WF_SH_O + 1) = so.y; WF_SH(WF_SH_O + 2) = so.z;
    WF_SH(WF_SH_D) = sd.x; WF_SH(WF_SH_D + 1) = sd.y; WF_SH(WF_SH_D + 2) = sd.z;
    WF_SH(WF_SH_A) = sa.x; WF_SH(WF_SH_A + 1) = sa.y; WF_SH(WF_SH_A + 2) = sa.z;
    WF_SH(WF_SH_TMAX) = shadow ? sr_tmax : 0.0f; WF_SH(WF_SH_TIME) = time; WF_SH(WF_SH_C) = shadow ? c : 0.0f;
    WF_SH(WF_SH_VALID) = (float)shadow;
}

#endif
