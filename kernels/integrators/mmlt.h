/* Multiplexed Metropolis light transport (Hachisuka, Kaplanyan and Dachsbacher 2014) over
 * BDPT: the engine's target (mlt/primary_sample.h) for a chain of path length k
 * (segments; the chain's tag) is one connection strategy (s, t), s + t = k + 1, picked by
 * the primary-sample coordinate MMLT_DIM_STRATEGY with probability 1 / n_strat, and its
 * MIS-weighted contribution times n_strat:
 *     f_k(u) = n_strat * w_{s,t}(x) * C_{s,t}(x),     C = f(x) / p_{s,t}(x),
 * so that the expectation of f_k over the unit hypercube is the image of paths of length k
 * (the power-heuristic weights of one path sum to 1 over its strategies). The subpaths
 * have exactly the lengths the strategy needs (no Russian roulette: the length is fixed),
 * and a strategy whose subpath ends early contributes 0.
 *
 * The primary-sample layout is BDPT's (integrators/bdpt.h: film, lens, time, camera
 * bounces, light subpath, connections at fixed offsets: separate camera, light and
 * connection streams, so a change of strategy shifts no other coordinate), with the
 * strategy coordinate after film, lens and time and the blocks sized for the chain's path
 * length k (camera subpaths of up to k + 1 vertices, light subpaths of up to k): a chain
 * stores and perturbs only the coordinates its length can read (MLT_TARGET_DIMS). Film: u[BD_FILM_X..+1] over the whole film (t >= 2); a
 * t = 1 strategy lands where its light vertex projects. */
#ifndef MLT_MMLT_H
#define MLT_MMLT_H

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
#include "scene/emission.h"
#include "scene/texture.h"
#include "scene/bsdf.h"
#include "integrators/pss.h"
#include "common/splat.h"
#include "integrators/bdpt.h"

#define MMLT_DIM_STRATEGY BD_FIXED_DIMS
#define MMLT_NO_RR        0xffffffffu     /* rr_depth that never starts Russian roulette */

/* The layout of the chains of path length k. */
MLT_INLINE BdLayout mmlt_layout_of(uint k) { return bd_layout(MMLT_DIM_STRATEGY + 1u, k + 1u, k); }
MLT_INLINE uint mmlt_dims(uint k) { return mmlt_layout_of(k).dims; }

/* Strategies of a path of k segments: s = 0 .. k (t = k + 1 - s), except that a path of
 * one segment (the camera sees an emitter) has only (0, 2); (1, 1) is not used. */
MLT_INLINE uint mmlt_strategies(uint k) { return k == 1u ? 1u : k + 1u; }

/* Strategy s of the path of k segments read via ps (t = k + 1 - s), MIS-weighted and times
 * n_strat: f_k at any point whose strategy coordinate picks s. film: the film position of
 * the point (t >= 2); a t = 1 strategy replaces it by where its light vertex projects. */
MLT_INLINE float3 mmlt_strategy(const SceneData* sc, const Pss* ps, float4 world, uint k, uint s, float time,
                                float2 lens, float2* film)
{
    float3 zero = (float3)(0.0f);
    uint n_strat = mmlt_strategies(k);
    uint t = k + 1u - s;
    if (s == 0u && t == 2u && sc->cam->hide_emitters != 0u) return zero;
    PathVertex cam[BDPT_CAM_CAP];
    PathVertex light[BDPT_LIGHT_CAP];
    BdLayout lay = mmlt_layout_of(k);
    if (bdpt_camera_subpath(sc, ps, &lay, *film, lens, time, t - 1u, MMLT_NO_RR, cam) != t) return zero;
    if (s >= 2u && bdpt_light_subpath(sc, ps, &lay, world, time, s, MMLT_NO_RR, light) != s) return zero;
    float weight;
    float2 film_s = *film;
    float3 c = bdpt_connect(sc, ps, &lay, world, time, cam, t, light, s, 0, &weight, &film_s, 0);
    if (!(weight > 0.0f)) return zero;
    if (t == 1u) *film = film_s;
    return c * (weight * (float)n_strat);
}

/* The strategy the coordinate MMLT_DIM_STRATEGY picks for paths of k segments. */
MLT_INLINE uint mmlt_pick(uint k, float u) { return k == 1u ? 0u : min((uint)(u * (float)mmlt_strategies(k)), k); }

MLT_INLINE float3 mmlt_sample(const SceneData* sc, const Pss* ps, float4 world, uint k, float2 film_scale,
                              float2* film)
{
    float u[BD_FIXED_DIMS + 1u];                  /* film (2), lens (2), time, strategy */
    pss_get_n(ps, BD_FILM_X, BD_FIXED_DIMS + 1u, u);
    *film = (float2)(u[BD_FILM_X], u[BD_FILM_X + 1u]) * film_scale;
    if (k < 1u || k > (uint)MLT_BDPT_MAX_DEPTH) return (float3)(0.0f);
    return mmlt_strategy(sc, ps, world, k, mmlt_pick(k, u[MMLT_DIM_STRATEGY]), u[BD_TIME],
                         (float2)(u[BD_LENS_U], u[BD_LENS_U + 1u]), film);
}

/* The coordinates strategy s of a path of k segments reads (t = k + 1 - s), as n <= 4
 * increasing ranges [r.x, r.y): film, lens, time and strategy; the camera bounces from
 * vertices 1 .. t - 2; for s >= 2 the light subpath's origin and its bounces from vertices
 * 1 .. s - 2; for s = 1 the NEE sample at vertex t - 1; for t = 1 the lens point for
 * vertex s - 1 (bdpt.h). tests/statistical/test_mmlt.py checks that f_k of a point does
 * not change when any other coordinate does. Returns n. */
MLT_INLINE uint mmlt_reads(uint k, uint s, uint2* r)
{
    BdLayout l = mmlt_layout_of(k);
    uint t = k + 1u - s, n = 0u;
    r[n++] = (uint2)(0u, MMLT_DIM_STRATEGY + 1u);
    if (t > 2u) r[n++] = (uint2)(l.cam_bounce, l.cam_bounce + BD_BOUNCE_DIMS * (t - 2u));
    if (s >= 2u) r[n++] = (uint2)(l.light_base, l.light_bounce + BD_BOUNCE_DIMS * (s - 2u));
    if (s == 1u) r[n++] = (uint2)(l.conn_nee + BD_NEE_DIMS * (t - 1u), l.conn_nee + BD_NEE_DIMS * t);
    if (t == 1u) r[n++] = (uint2)(l.conn_lens + BD_LENS_DIMS * (s - 1u), l.conn_lens + BD_LENS_DIMS * s);
    return n;
}

/* MLT_TARGET_COMMIT for chains of k segments: the coordinates the current state's strategy
 * reads and those the proposal's reads (mlt/primary_sample.h), each once: a proposal commonly reads
 * a third of the coordinates stored for its length. */
MLT_INLINE void mmlt_commit(const Pss* ps, __global float* u_cur, uint k)
{
    uint2 rx[4], ry[4];
    uint sx = mmlt_pick(k, u_cur[ps->base + MMLT_DIM_STRATEGY * ps->stride]);   /* before it is overwritten */
    uint sy = mmlt_pick(k, pss_get(ps, MMLT_DIM_STRATEGY));
    uint nx = mmlt_reads(k, sx, rx), ny = mmlt_reads(k, sy, ry);
    for (uint j = 0u; j < ny; ++j) pss_commit_range(ps, u_cur, ry[j].x, ry[j].y);
    for (uint i = 0u; i < nx; ++i) {              /* the parts of rx[i] outside every ry */
        uint a = rx[i].x;
        for (uint j = 0u; j < ny && a < rx[i].y; ++j) {
            if (ry[j].y <= a) continue;
            if (ry[j].x >= rx[i].y) break;
            if (ry[j].x > a) pss_commit_range(ps, u_cur, a, ry[j].x);
            a = ry[j].y;
        }
        if (a < rx[i].y) pss_commit_range(ps, u_cur, a, rx[i].y);
    }
}

/* MMLT's target setup and tags (its kernels' parameters: MLT_MMLT_TARGET_PARAMS): bootstrap
 * sample i explores path length depth_lo + i mod n_depths. MMLT_SCENE_SETUP declares the scene sc,
 * MMLT_SETUP also film_scale (the film's size in pixels, for kernels that map a sample to the film). */
#define MMLT_SCENE_SETUP SceneData sc; MLT_SCENE_INIT(sc);
#define MMLT_SETUP MMLT_SCENE_SETUP \
    float2 film_scale = (float2)((float)sc.cam->width, (float)sc.cam->height);
#define MMLT_TAG(i) (depth_lo + (i) % n_depths)

#endif
