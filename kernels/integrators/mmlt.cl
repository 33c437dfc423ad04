/* Multiplexed Metropolis light transport (Hachisuka, Kaplanyan and Dachsbacher 2014) over
 * BDPT: the engine's target (integrators/mlt_engine.h) for a chain of path length k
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
 * reads and those the proposal's reads (mlt_engine.h), each once: a proposal commonly reads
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

/* The layout the host sizes the chains' state by: out[0] the primary-sample dimensions of
 * the longest paths compiled for, out[1] the first of the two film coordinates, out[2] the
 * strategy coordinate. */
__kernel MLT_KERNEL_HINT void mmlt_layout(MLT_KARGS_mmlt_layout)
{
    if (get_global_id(0) != 0u) return;
    out[0] = mmlt_dims((uint)MLT_BDPT_MAX_DEPTH);
    out[1] = BD_FILM_X;
    out[2] = MMLT_DIM_STRATEGY;
}

/* mmlt_reads for the host (tests): out[0] = n, out[1 + 2 j], out[2 + 2 j] = range j. */
__kernel MLT_KERNEL_HINT void mmlt_reads_of(MLT_KARGS_mmlt_reads_of)
{
    if (get_global_id(0) != 0u) return;
    uint2 r[4];
    uint n = mmlt_reads(k, s, r);
    out[0] = n;
    for (uint j = 0u; j < n; ++j) { out[1u + 2u * j] = r[j].x; out[2u + 2u * j] = r[j].y; }
}

#define MLT_TARGET_PARAMS MLT_MMLT_TARGET_PARAMS   /* scene, world, depth_lo, n_depths */
#define MLT_TARGET_SETUP SceneData sc; MLT_SCENE_INIT(sc); \
    float2 film_scale = (float2)((float)sc.cam->width, (float)sc.cam->height);
/* bootstrap sample i explores path length depth_lo + i mod n_depths */
#define MLT_TARGET_TAG(i) (depth_lo + (i) % n_depths)
#define MLT_TARGET_DIMS(tag) mmlt_dims(tag)
#define MLT_TARGET_COMMIT(ps, u_cur, tag) mmlt_commit((ps), (u_cur), (tag))
#define MLT_TARGET_EVAL(ps, film, tag) mmlt_sample(&sc, (ps), world, (tag), film_scale, (film))

#include "integrators/mlt_engine.h"

/* Every strategy of one point of length k at once (the candidate pool, mmlt_pool): one
 * camera subpath of k + 1 vertices and one light subpath of k, each strategy connecting
 * their prefixes. A prefix is the subpath mmlt_strategy traces for that strategy (no
 * Russian roulette; the connection and its MIS weight overwrite, then restore, what tracing
 * further changed at the connected vertices), so out[s] is f_k at this point with the
 * strategy coordinate in stratum s, bit for bit. out[s] for s >= n_strat: 0. */
MLT_INLINE void mmlt_all_strategies(const SceneData* sc, const Pss* ps, float4 world, uint k, float2 film_scale,
                                    __global float* out)
{
    for (uint s = 0u; s <= (uint)MLT_BDPT_MAX_DEPTH; ++s) out[s] = 0.0f;
    if (k < 1u || k > (uint)MLT_BDPT_MAX_DEPTH) return;
    float u[BD_FIXED_DIMS];
    pss_get_n(ps, BD_FILM_X, BD_FIXED_DIMS, u);
    float2 film = (float2)(u[BD_FILM_X], u[BD_FILM_X + 1u]) * film_scale;
    float time = u[BD_TIME];
    PathVertex cam[BDPT_CAM_CAP];
    PathVertex light[BDPT_LIGHT_CAP];
    BdLayout lay = mmlt_layout_of(k);
    uint n_cam = bdpt_camera_subpath(sc, ps, &lay, film, (float2)(u[BD_LENS_U], u[BD_LENS_U + 1u]), time, k,
                                     MMLT_NO_RR, cam);
    uint n_light = k >= 2u ? bdpt_light_subpath(sc, ps, &lay, world, time, k, MMLT_NO_RR, light) : 0u;
    uint n_strat = mmlt_strategies(k);
    for (uint s = 0u; s < n_strat; ++s) {
        uint t = k + 1u - s;
        if (n_cam < t || (s >= 2u && n_light < s)) continue;
        if (s == 0u && t == 2u && sc->cam->hide_emitters != 0u) continue;
        float weight;
        float2 film_s = film;
        float3 c = bdpt_connect(sc, ps, &lay, world, time, cam, t, light, s, 0, &weight, &film_s, 0);
        if (!(weight > 0.0f)) continue;
        float3 L = c * (weight * (float)n_strat);
        uint bad = 0u;
        out[s] = mlt_sanitize(&L, &bad);
    }
}

/* The candidate pool: point i of the bootstrap stream (length depth_lo + i mod n_depths)
 * with every strategy s: out_f[(MLT_BDPT_MAX_DEPTH + 1) i + s] = f_k (0 for no strategy). */
__kernel MLT_KERNEL_HINT void mmlt_pool(MLT_KARGS_mmlt_pool)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    MLT_TARGET_SETUP
    uint i = index_base + gid;
    Pss ps = pss_independent(key, i, 0u);
    mmlt_all_strategies(&sc, &ps, world, MLT_TARGET_TAG(i), film_scale,
                        out_f + (size_t)((uint)MLT_BDPT_MAX_DEPTH + 1u) * gid);
}

/* Chain start from candidate (i, s), candidate[c] = (MLT_BDPT_MAX_DEPTH + 1) i + s: point i
 * of the bootstrap stream with its strategy coordinate moved into stratum s (its position
 * within the stratum kept), evaluated again (mlt_init_chains for candidates). */
__kernel MLT_KERNEL_HINT void mmlt_init_chains(MLT_KARGS_mmlt_init_chains)
{
    uint c = get_global_id(0);
    if (c >= n_chains || candidate[c] == NULL_INDEX) return;    /* NULL_INDEX: the chain keeps its state */
    MLT_TARGET_SETUP
    uint i = candidate[c] / ((uint)MLT_BDPT_MAX_DEPTH + 1u);
    uint s = candidate[c] % ((uint)MLT_BDPT_MAX_DEPTH + 1u);
    uint k = MLT_TARGET_TAG(i);
    Pss ps = pss_independent(key, i, 0u);
    ps.n_dims = min(mmlt_dims(k), n_dims); ps.stride = MLT_PSS_STRIDE(aos, n_chains); ps.base = MLT_PSS_BASE(aos, c, n_dims);
    pss_commit(&ps, u_cur);
    float n_strat = (float)mmlt_strategies(k);
    float v = pss_get(&ps, MMLT_DIM_STRATEGY) * n_strat;
    float u_s = ((float)s + (v - mlt_floor(v))) / n_strat;
    if (mmlt_pick(k, u_s) != s) u_s = ((float)s + 0.5f) / n_strat;
    u_cur[ps.base + MMLT_DIM_STRATEGY * ps.stride] = u_s;
    float u[BD_FIXED_DIMS];
    pss_get_n(&ps, BD_FILM_X, BD_FIXED_DIMS, u);
    float2 film = (float2)(u[BD_FILM_X], u[BD_FILM_X + 1u]) * film_scale;
    float3 L = mmlt_strategy(&sc, &ps, world, k, s, u[BD_TIME], (float2)(u[BD_LENS_U], u[BD_LENS_U + 1u]), &film);
    uint bad = 0u;
    chain_I[c] = mlt_sanitize(&L, &bad);
    chain_tag[c] = k;
    vstore3(L, c, chain_L);
    vstore2(film, c, chain_film);
}
