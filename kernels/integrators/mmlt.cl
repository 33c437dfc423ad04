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

MLT_INLINE float3 mmlt_sample(const SceneData* sc, const Pss* ps, float4 world, uint k, float2 film_scale,
                              float2* film)
{
    float u[BD_FIXED_DIMS + 1u];                  /* film (2), lens (2), time, strategy */
    pss_get_n(ps, BD_FILM_X, BD_FIXED_DIMS + 1u, u);
    *film = (float2)(u[BD_FILM_X], u[BD_FILM_X + 1u]) * film_scale;
    float3 zero = (float3)(0.0f);
    if (k < 1u || k > (uint)MLT_BDPT_MAX_DEPTH) return zero;
    uint n_strat = mmlt_strategies(k);
    uint s = k == 1u ? 0u : min((uint)(u[MMLT_DIM_STRATEGY] * (float)n_strat), n_strat - 1u);
    uint t = k + 1u - s;
    if (s == 0u && t == 2u && sc->cam->hide_emitters != 0u) return zero;
    float time = u[BD_TIME];
    PathVertex cam[BDPT_CAM_CAP];
    PathVertex light[BDPT_LIGHT_CAP];
    BdLayout lay = mmlt_layout_of(k);
    if (bdpt_camera_subpath(sc, ps, &lay, *film, (float2)(u[BD_LENS_U], u[BD_LENS_U + 1u]), time, t - 1u, MMLT_NO_RR,
                            cam) != t)
        return zero;
    if (s >= 2u && bdpt_light_subpath(sc, ps, &lay, world, time, s, MMLT_NO_RR, light) != s) return zero;
    float weight;
    float2 film_s = *film;
    float3 c = bdpt_connect(sc, ps, &lay, world, time, cam, t, light, s, &weight, &film_s);
    if (!(weight > 0.0f)) return zero;
    if (t == 1u) *film = film_s;
    return c * (weight * (float)n_strat);
}

/* The layout the host sizes the chains' state by: out[0] the primary-sample dimensions of
 * the longest paths compiled for, out[1] the first of the two film coordinates, out[2] the
 * strategy coordinate. */
__kernel void mmlt_layout(MLT_KARGS_mmlt_layout)
{
    if (get_global_id(0) != 0u) return;
    out[0] = mmlt_dims((uint)MLT_BDPT_MAX_DEPTH);
    out[1] = BD_FILM_X;
    out[2] = MMLT_DIM_STRATEGY;
}

#define MLT_TARGET_PARAMS MLT_MMLT_TARGET_PARAMS   /* scene, world, depth_lo, n_depths */
#define MLT_TARGET_SETUP SceneData sc; MLT_SCENE_INIT(sc); \
    float2 film_scale = (float2)((float)sc.cam->width, (float)sc.cam->height);
/* bootstrap sample i explores path length depth_lo + i mod n_depths */
#define MLT_TARGET_TAG(i) (depth_lo + (i) % n_depths)
#define MLT_TARGET_DIMS(tag) mmlt_dims(tag)
#define MLT_TARGET_EVAL(ps, film, tag) mmlt_sample(&sc, (ps), world, (tag), film_scale, (film))

#include "integrators/mlt_engine.h"
