/* Wavefront probe: the path tracer's vertex (integrators/path.h path_li, one loop iteration)
 * split into kernels over queues of paths in global memory, to measure whether PoCL's
 * work-item vectoriser runs the shading 16 (or 8) paths at a time when nothing but
 * straight-line shading is in a work-item. bench/bench_wavefront.py drives them; the host
 * declares every buffer layout and passes it by -D (bench_wavefront.py layout_defines):
 *   WF_STATE_WORDS, WF_SHADOW_WORDS, WF_HIT_WORDS  words per path of each buffer;
 *   WF_S_* / WF_SH_* / WF_H_*  the word of each field;
 *   WF_AOS  0: word w of path i at w * n + i (SoA), 1: at i * WORDS + w (AoS);
 *   WF_ITEMS  paths per work-item of wf_shade, one after the other (1: straight line; > 1
 *             puts a loop around the shading, the megakernel's shape, which keeps PoCL's
 *             work-item loop from being innermost);
 *   WF_HINT   1: wf_shade with MLT_KERNEL_HINT too (below);
 *   WF_SCALAR 1: the diffuse-only shade in scalars, written for the vectoriser (below;
 *             needs WF_DIFFUSE 1 for its WF_CDF_STEPS);
 *   WF_DIFFUSE  1: the specialised shade (triangles, diffuse BSDFs without textures or
 *             opacity, triangle area lights, the light pick as WF_CDF_STEPS fixed
 *             bisection steps): the same results as the general one on such a scene.
 * One path's stage, as path_li's loop body at vertex `depth`: wf_intersect (closest hit of
 * the state's ray), wf_shade (emission with MIS, next-event sample, BSDF sample, roulette:
 * writes the shadow ray with its pending contribution a * c and the next ray),
 * wf_intersect of the shadow rays (any hit), wf_connect (L += a * c where unoccluded, the
 * same expression as path_li's). */
#define MLT_INLINE_SHADING 1      /* common/portable.h: surface_at, light_sample inlined as in path.cl */
#include "common/portable.h"
#include "common/types.h"
#include "common/rng.h"
#include "common/math.h"
#include "common/sampling.h"
#include "geometry/scene_data.h"
#include "geometry/ray.h"
#include "geometry/triangle.h"
#include "geometry/sphere.h"
#include "geometry/bvh.h"
#include "scene/surface.h"
#include "scene/camera.h"
#include "scene/lights.h"
#include "scene/texture.h"
#include "scene/bsdf.h"
#include "integrators/pss.h"
#include "integrators/path.h"

#include "integrators/path_wavefront.h"

/* Camera rays of paths [0, n): path i is sample sample_base + i / npix of pixel i % npix,
 * as path_trace_pixel's sample k of pixel gid (path_sample: the same PSS coordinates). */
__kernel MLT_KERNEL_HINT void wf_camera(MLT_KARGS_wf_camera)
{
    uint i = get_global_id(0);
    if (i >= n) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    __global float* st = state;
    uint w = sc.cam->width, npix = w * sc.cam->height;
    uint gid = i % npix, smp = sample_base + i / npix;
    Pss ps = pss_independent(rng_key(seed, MLT_RNG_PATH), gid, smp);
    float u[PSS_VERTEX_BASE];
    pss_get_n(&ps, 0u, PSS_VERTEX_BASE, u);
    float2 film = (float2)((float)(gid % w), (float)(gid / w)) + (float2)(u[PSS_FILM_X], u[PSS_FILM_Y]);
    Ray r = camera_ray(sc.cam, film, (float2)(u[PSS_LENS_U], u[PSS_LENS_V]), u[PSS_TIME]);
    WF_SET3(WF_S_O, r.o); WF_SET3(WF_S_D, r.d);
    WF_ST(WF_S_TMIN) = r.tmin; WF_ST(WF_S_TMAX) = r.tmax; WF_ST(WF_S_TIME) = r.time;
    WF_SET3(WF_S_BETA, (float3)(1.0f)); WF_SET3(WF_S_L, (float3)(0.0f));
    WF_ST(WF_S_ETA) = 1.0f; WF_ST(WF_S_PREV_PDF) = 1.0f; WF_ST(WF_S_PREV_DELTA) = 1.0f;
    WF_SET3(WF_S_PREV_P, r.o);
    WF_ST(WF_S_PIXEL) = as_float(gid); WF_ST(WF_S_SAMPLE) = as_float(smp);
}

/* Closest (any_hit 0) or any hit of each path's ray: the state's (shadow 0) or its shadow
 * ray (shadow 1, tmin 0; a path without one: a miss). hits: t, prim, b1, b2. */
__kernel MLT_KERNEL_HINT void wf_intersect(MLT_KARGS_wf_intersect)
{
    uint i = get_global_id(0);
    if (i >= n) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    Ray r;
    Hit h;
    h.prim = NULL_INDEX; h.t = 0.0f; h.b1 = 0.0f; h.b2 = 0.0f;
    if (shadow) {
        __global const float* sh = rays;
        r.o = (float3)(WF_SH(WF_SH_O), WF_SH(WF_SH_O + 1), WF_SH(WF_SH_O + 2));
        r.d = (float3)(WF_SH(WF_SH_D), WF_SH(WF_SH_D + 1), WF_SH(WF_SH_D + 2));
        r.tmin = 0.0f; r.tmax = WF_SH(WF_SH_TMAX); r.time = WF_SH(WF_SH_TIME);
        if (WF_SH(WF_SH_VALID) != 0.0f) h = bvh_intersect(&sc, &r, (int)any_hit);
    } else {
        __global const float* st = rays;
        r.o = WF_ST3(WF_S_O); r.d = WF_ST3(WF_S_D);
        r.tmin = WF_ST(WF_S_TMIN); r.tmax = WF_ST(WF_S_TMAX); r.time = WF_ST(WF_S_TIME);
        h = bvh_intersect(&sc, &r, (int)any_hit);
    }
    WF_HT(WF_H_T) = h.t; WF_HT(WF_H_PRIM) = as_float(h.prim); WF_HT(WF_H_B1) = h.b1; WF_HT(WF_H_B2) = h.b2;
}

#if WF_DIFFUSE
/* surface_at for a triangle without uvs or a normal map (its first branch) */
MLT_INLINE Surface wf_surface_tri(const SceneData* sc, const Ray* r, const Hit* h)
{
    Surface s;
    uint tri = h->prim;
    float3 p0, p1, p2;
    tri_vertices(sc, tri, r->time, &p0, &p1, &p2);
    float b1 = h->b1, b2 = h->b2, b0 = 1.0f - b1 - b2;
    s.prim = tri;
    s.p = b0 * p0 + b1 * p1 + b2 * p2;
    s.ng = mlt_normalize(mlt_cross(p1 - p0, p2 - p0));
    s.ns = tri_shading_normal(sc, tri, b1, b2, s.ng);
    s.uv = (float2)(b1, b2);
    s.material = sc->tri_info[tri].material;
    s.light = sc->tri_info[tri].light;
    s.frame = frame_from_normal(s.ns);
    return s;
}

/* light_sample for triangle area lights, the pick by wf_light_pick */
MLT_INLINE LightSample wf_light_tri(const SceneData* sc, float3 p, float time, float u_sel, float2 u)
{
    LightSample ls;
    ls.Li = (float3)(0.0f); ls.pdf_w = 0.0f; ls.delta = 0; ls.dist = MLT_INF; ls.dir = (float3)(0.0f, 0.0f, 1.0f);
    ls.light = NULL_INDEX; ls.p = p; ls.n = ls.dir;
    uint li = wf_light_pick(sc, u_sel);
    float pmf = light_pmf(sc, li);
    if (!(pmf > 0.0f)) return ls;
    ls.light = li;
    uint prim = sc->lights[li].prim;
    float3 p0, p1, p2;
    tri_vertices(sc, prim, time, &p0, &p1, &p2);
    float2 b = sample_triangle_bary(u);
    float3 p_l = (1.0f - b.x - b.y) * p0 + b.x * p1 + b.y * p2;
    float3 n_l = mlt_normalize(mlt_cross(p1 - p0, p2 - p0));
    float3 ns_l = tri_shading_normal(sc, prim, b.x, b.y, n_l);
    float3 d = p_l - p;
    float d2 = mlt_dot(d, d);
    if (d2 <= 0.0f) return ls;
    ls.dist = mlt_sqrt(d2); ls.dir = d / ls.dist;
    ls.p = p_l; ls.n = emitting_normal(n_l, ns_l);
    ls.Li = area_emitted(sc, li, ns_l, -ls.dir);
    /* area_pdf_w's triangle case */
    float area = 0.5f * mlt_length(mlt_cross(p1 - p0, p2 - p0));
    float cos_l = mlt_fabs(mlt_dot(n_l, d)) / mlt_sqrt(d2);
    ls.pdf_w = cos_l <= 0.0f || area <= 0.0f ? 0.0f : pmf * d2 / (area * cos_l);
    if (ls.pdf_w <= 0.0f) ls.Li = (float3)(0.0f);
    return ls;
}
#define WF_SURFACE wf_surface_tri
#define WF_LIGHT_SAMPLE wf_light_tri
/* diffuse_eval / diffuse_sample with the reflectance c0 */
#define WF_EVAL(sc, m, uv, wi, wo, pdf) \
    ((wi).z <= 0.0f || (wo).z <= 0.0f ? (*(pdf) = 0.0f, (float3)(0.0f)) \
     : (*(pdf) = pdf_cosine_hemisphere_w(wo), garr3((m)->c0) * (MLT_INV_PI * (wo).z)))
MLT_INLINE BsdfSample wf_diffuse_sample(__global const Material* m, float3 wi, float2 u)
{
    BsdfSample bs = bsdf_sample_none();
    if (wi.z <= 0.0f) return bs;
    bs.wo = sample_cosine_hemisphere(u);
    bs.pdf_w = pdf_cosine_hemisphere_w(bs.wo);
    if (bs.pdf_w <= 0.0f) return bs;
    bs.weight = garr3(m->c0);
    return bs;
}
#define WF_SAMPLE(sc, m, uv, wi, ul, u) wf_diffuse_sample(m, wi, u)
#define WF_IS_DELTA(m) 0
#else
#define WF_SURFACE surface_at
#define WF_LIGHT_SAMPLE light_sample
#define WF_EVAL bsdf_eval
#define WF_SAMPLE bsdf_sample
#define WF_IS_DELTA bsdf_is_delta
#endif

/* path_li's loop body at vertex `depth` for path i, from the hit of its ray */
MLT_HOT_INLINE void wf_shade_one(const SceneData* sc, __global float* st, __global const float* hits, __global float* sh,
                                 __global uint* alive, uint i, uint n, uint depth, uint key, uint max_depth, uint rr_depth)
{
    Ray ray;
    ray.o = WF_ST3(WF_S_O); ray.d = WF_ST3(WF_S_D);
    ray.tmin = WF_ST(WF_S_TMIN); ray.tmax = WF_ST(WF_S_TMAX); ray.time = WF_ST(WF_S_TIME);
    float3 beta = WF_ST3(WF_S_BETA), L = WF_ST3(WF_S_L), prev_p = WF_ST3(WF_S_PREV_P);
    float eta = WF_ST(WF_S_ETA), prev_pdf_w = WF_ST(WF_S_PREV_PDF);
    int prev_delta = WF_ST(WF_S_PREV_DELTA) != 0.0f;
    Hit h;
    h.t = WF_HT(WF_H_T); h.prim = as_uint(WF_HT(WF_H_PRIM)); h.b1 = WF_HT(WF_H_B1); h.b2 = WF_HT(WF_H_B2);
    uint hide = sc->cam->hide_emitters;
    int live = 0, shadow = 0;
    float3 sr_o = (float3)(0.0f), sr_d = (float3)(0.0f), a = (float3)(0.0f);
    float sr_tmax = 0.0f, c = 0.0f;
    do {
        if (h.prim == NULL_INDEX) {
#if !WF_DIFFUSE
            if (sc->env_light != NULL_INDEX && !(depth == 0u && hide)) {
                float pdf_l;
                float3 Le = infinite_eval(sc, sc->env_light, ray.d, &pdf_l);
                L += beta * Le * (prev_delta ? 1.0f : mis_balance(prev_pdf_w, pdf_l));
            }
#endif
            break;
        }
        Surface s = WF_SURFACE(sc, &ray, &h);
        float3 wi_w = -ray.d;
        if (s.light != NULL_INDEX && !(depth == 0u && hide)) {
            float3 Le = area_emitted(sc, s.light, s.ns, wi_w);
            if (max3(Le) > 0.0f) {
                float w = 1.0f;
                if (!prev_delta) w = mis_balance(prev_pdf_w, area_pdf_w(sc, s.light, prev_p, s.p, s.ng, ray.time));
                L += beta * Le * w;
            }
        }
        if (depth + 1u >= max_depth) break;

        float u[PSS_VERTEX_DIMS];
        Pss ps = pss_independent(key, as_uint(WF_ST(WF_S_PIXEL)), as_uint(WF_ST(WF_S_SAMPLE)));
        pss_get_n(&ps, PSS_VERTEX_BASE + PSS_VERTEX_DIMS * depth, PSS_VERTEX_DIMS, u);
        __global const Material* m = &sc->materials[s.material];
        float3 wi = frame_to_local(&s.frame, wi_w);

        /* next-event estimation: the shadow ray and its contribution if unoccluded */
        if (!WF_IS_DELTA(m)) {
            LightSample ls = WF_LIGHT_SAMPLE(sc, s.p, ray.time, u[PSS_V_LIGHT_SEL],
                                             (float2)(u[PSS_V_LIGHT_U], u[PSS_V_LIGHT_V]));
            if (ls.pdf_w > 0.0f && max3(ls.Li) > 0.0f) {
                float bsdf_pdf;
                float3 f = WF_EVAL(sc, m, s.uv, wi, frame_to_local(&s.frame, ls.dir), &bsdf_pdf);
                if (max3(f) > 0.0f) {
                    shadow = 1;
                    sr_o = ray_offset(s.p, s.ng, ls.dir);
                    sr_d = ls.dir;
                    sr_tmax = shadow_tmax(s.p, ls.dir, ls.dist);
                    float w = ls.delta ? 1.0f : mis_balance(ls.pdf_w, bsdf_pdf);
                    a = beta * f * ls.Li;
                    c = w / ls.pdf_w;
                }
            }
        }

        /* BSDF sampling */
        BsdfSample bs = WF_SAMPLE(sc, m, s.uv, wi, u[PSS_V_LOBE], (float2)(u[PSS_V_BSDF_U], u[PSS_V_BSDF_V]));
        if (bs.pdf_w <= 0.0f || max3(bs.weight) <= 0.0f) break;
        float3 wo_w = frame_to_world(&s.frame, bs.wo);
        beta *= bs.weight;
        eta *= bs.eta;
        prev_pdf_w = bs.pdf_w; prev_delta = bs.delta; prev_p = s.p;
        ray.o = ray_offset(s.p, s.ng, wo_w);
        ray.d = wo_w; ray.tmin = 0.0f; ray.tmax = MLT_INF;

        /* Russian roulette */
        float beta_max = max3(beta);
        if (depth + 1u >= rr_depth) {
            float q = mlt_fmin(beta_max * eta * eta, 0.95f);
            if (!(u[PSS_V_RR] < q)) break;
            beta /= q;
        }
        if (!(beta_max > 0.0f)) break;
        live = 1;
    } while (0);
    WF_SET3(WF_S_L, L);
    alive[i] = (uint)live;
    if (live) {
        WF_SET3(WF_S_O, ray.o); WF_SET3(WF_S_D, ray.d);
        WF_ST(WF_S_TMIN) = ray.tmin; WF_ST(WF_S_TMAX) = ray.tmax;
        WF_SET3(WF_S_BETA, beta); WF_SET3(WF_S_PREV_P, prev_p);
        WF_ST(WF_S_ETA) = eta; WF_ST(WF_S_PREV_PDF) = prev_pdf_w; WF_ST(WF_S_PREV_DELTA) = (float)prev_delta;
    }
    WF_SHSET3(WF_SH_O, sr_o); WF_SHSET3(WF_SH_D, sr_d); WF_SHSET3(WF_SH_A, a);
    WF_SH(WF_SH_TMAX) = sr_tmax; WF_SH(WF_SH_TIME) = ray.time; WF_SH(WF_SH_C) = c;
    WF_SH(WF_SH_VALID) = (float)shadow;
}

#if WF_SCALAR   /* integrators/path_wavefront.h */
#define WF_SHADE_ONE wf_shade_scalar
#else
#define WF_SHADE_ONE wf_shade_one
#endif

/* Paths [0, n) at vertex depth: state in place; shadow: the shadow ray and a, c; alive: 1
 * where the path goes on (its next ray in the state). */
/* Intel's CPU runtime vectorises a kernel without the float4 hint across work-items
 * (common/portable.h MLT_KERNEL_HINT): every other kernel here has it, wf_shade only with
 * -D WF_HINT 1 */
#if WF_HINT
__kernel MLT_KERNEL_HINT void wf_shade(MLT_KARGS_wf_shade)
#else
__kernel void wf_shade(MLT_KARGS_wf_shade)
#endif
{
    uint g = get_global_id(0);
    if (g * WF_ITEMS >= n) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    uint key = rng_key(seed, MLT_RNG_PATH);
#if WF_ITEMS == 1
    WF_SHADE_ONE(&sc, state, hits, shadow, alive, g, n, depth, key, max_depth, rr_depth);
#else
    for (uint j = 0u; j < WF_ITEMS; ++j) {
        uint i = g * WF_ITEMS + j;
        if (i < n) WF_SHADE_ONE(&sc, state, hits, shadow, alive, i, n, depth, key, max_depth, rr_depth);
    }
#endif
}

/* L += a * c where the shadow ray was traced and hit nothing (hits: its any-hit query);
 * written in scalars: a float3 value in a kernel keeps PoCL's work-item loop from being
 * vectorised (LLVM's loop vectoriser takes scalar-typed instructions only) */
__kernel MLT_KERNEL_HINT void wf_connect(MLT_KARGS_wf_connect)
{
    uint i = get_global_id(0);
    if (i >= n) return;
    __global float* st = state;
    __global const float* sh = shadow;
    if (WF_SH(WF_SH_VALID) != 0.0f && as_uint(WF_HT(WF_H_PRIM)) == NULL_INDEX) {
        float c = WF_SH(WF_SH_C);
        WF_ST(WF_S_L) += WF_SH(WF_SH_A) * c;
        WF_ST(WF_S_L + 1) += WF_SH(WF_SH_A + 1) * c;
        WF_ST(WF_S_L + 2) += WF_SH(WF_SH_A + 2) * c;
    }
}

/* The memory traffic of a wavefront stage alone: WF_TRAFFIC_WORDS words of each of n paths
 * read from src and written to dst at the same places (SoA: word w of path i at w * n + i),
 * each scaled by 1 + 2^-23 (so that the store depends on the load); the loop over words has
 * a constant trip count and is unrolled, leaving the work-item loop innermost */
__kernel MLT_KERNEL_HINT void wf_traffic(MLT_KARGS_wf_traffic)
{
    uint i = get_global_id(0);
    if (i >= n) return;
#pragma unroll
    for (uint w = 0u; w < WF_TRAFFIC_WORDS; ++w) dst[(size_t)w * n + i] = src[(size_t)w * n + i] * 1.00000012f;
}
