/* mlt's passes beside its chains (integrators/path_space.cl), the path tracer's and BDPT's with
 * their hooks.
 * Without -D MLT_BDPT_MAX_DEPTH, the side pass: the part of path space the chains leave out,
 * path traced apart. The path tracer (integrators/path.h) with its per-vertex weight hook:
 * each contribution times 1 for a path on which the camera sees an emitter directly or
 * through delta bounces alone (E S* L, path_space_split.h path_specular_only), else 1 - h (path_space_split.h
 * path_short_edge_h with d0 = short_edge; h = 1 when short_edge is 0); with -D MLT_SPLIT_DIRECT
 * also 1 for the paths E S* D L (path_space_split.h path_direct_only: next-event estimation
 * from the first non-delta vertex, or an emitter hit by sampling its BSDF); with
 * -D MLT_SPLIT_DIRECT_MNEE (and -D MLT_PATH_MANIFOLD_NEE: path.h's manifold next-event
 * estimation, MIS-weighted against BSDF sampling) 1 for E S* D T* L (T: the refractions of
 * path_split_vertex.h path_split_refraction, at most MLT_MANIFOLD_MAX): next-event estimation,
 * manifold or not, from D, and emitter hits after D and such refractions alone (with
 * -D MLT_SPLIT_DIRECT_SOLVED only where the manifold solve from D gives their chain back:
 * path_hook_mnee_unsolved). Manifold
 * next-event estimation from a later vertex weighs 1 - h as the emitter hits of its paths do
 * (0 skips it). A walk ends as soon as
 * its every later contribution would weigh 0. One work-item per pixel, as path.cl.
 * With -D MLT_BDPT_MAX_DEPTH, the chains' share of each path length for b: BDPT's per-length
 * sums (bdpt.cl bdpt_trace_lengths) with its length hook: without the paths E S+ L (and
 * E S* D L, E S* D T* L with -D MLT_SPLIT_DIRECT_MNEE, with -D MLT_SPLIT_DIRECT), each
 * path times h (short_edge > 0). */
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
#include "integrators/path_split_vertex.h"
#if defined(MLT_PATH_MANIFOLD_NEE) || defined(MLT_SPLIT_DIRECT_SOLVED)
#include "integrators/manifold.h"
#endif

#ifndef MLT_BDPT_MAX_DEPTH
#define MLT_PATH_HOOK 1
typedef struct {
    float d0;             /* short_edge */
    int specular;         /* every vertex so far is a delta event */
    int prev_non_delta;   /* the previous vertex is a non-delta surface vertex */
    int pending;          /* the first edge between non-delta vertices ends at the previous
                             vertex: h_pending, if this vertex turns out delta */
    int h_known;          /* h of every later contribution is h_path */
    int direct;           /* the previous vertex is the first non-delta one (E S* D so far;
                             with MLT_SPLIT_DIRECT_MNEE E S* D T*, n_t of them) */
    int n_t;
    float h_pending, h_path;
} PathHook;
#define MLT_PATH_HOOK_PARAMS , float short_edge
#define MLT_PATH_HOOK_ARGS , short_edge

MLT_INLINE void path_hook_init(PathHook* hk, float short_edge)
{
    hk->d0 = short_edge;
    hk->specular = 1; hk->prev_non_delta = 0; hk->pending = 0; hk->h_known = 0;
    hk->h_pending = 1.0f; hk->h_path = 1.0f;
    hk->direct = 0; hk->n_t = 0;
}

#ifdef MLT_SPLIT_DIRECT
#define PATH_HOOK_DIRECT 1     /* E S* D L is the side pass's */
#else
#define PATH_HOOK_DIRECT 0
#endif

/* The side's share of a path that ends at the next vertex by next-event estimation from it
 * (it is non-delta there, so the path is not E S* L: 1 - h, h = 1 unless known; with
 * MLT_SPLIT_DIRECT 1 where every vertex before it is delta: E S* D L) */
MLT_INLINE float path_hook_nee(const PathHook* hk)
{
    if (PATH_HOOK_DIRECT && hk->specular) return 1.0f;
    return hk->h_known ? 1.0f - hk->h_path : 0.0f;
}

/* ... or on an emitter there (1 as well for E S* L, and with MLT_SPLIT_DIRECT for E S* D L) */
MLT_INLINE float path_hook_emitter(const PathHook* hk)
{
    int direct = PATH_HOOK_DIRECT && hk->direct;
    if (hk->specular || direct) return 1.0f;
    return hk->h_known ? 1.0f - hk->h_path : 0.0f;
}

/* ... or manifold next-event estimation from the vertex p (prev_p the one before), whose
 * paths p T+ L have the same weight as their emitter hits by BSDF sampling (path_hook_emitter
 * after path_hook_scatter at p and the T): 1 from D; 1 - h, h of the edge prev_p p where it
 * is the first between non-delta vertices (a delta vertex follows it) */
MLT_INLINE float path_hook_mnee(const PathHook* hk, float3 p, float3 prev_p)
{
    if (PATH_HOOK_DIRECT && hk->specular) return 1.0f;
    if (hk->h_known) return 1.0f - hk->h_path;
    if (hk->pending || !hk->prev_non_delta || !(hk->d0 > 0.0f)) return 0.0f;
    return 1.0f - short_edge_h(mlt_length(p - prev_p), hk->d0);
}

/* ... or on an emitter there after a chain of refractions that the manifold strategy's solve
 * does not give back: with MLT_SPLIT_DIRECT_SOLVED 0 on E S* D T+ L (such paths are the
 * chains', path_space_split.h path_mnee_solves), else 1 (BSDF sampling's alone) */
MLT_INLINE float path_hook_mnee_unsolved(const PathHook* hk)
{
#ifdef MLT_SPLIT_DIRECT_SOLVED
    return hk->direct && hk->n_t > 0 ? 0.0f : 1.0f;
#else
    (void)hk;
    return 1.0f;
#endif
}

MLT_INLINE int path_hook_scatter(PathHook* hk, float3 p, float3 prev_p, const BsdfSample* bs,
                                 __global const Material* m, float3 wi)
{
    int delta = bs->delta;
    if (!hk->h_known) {
        if (hk->pending) {                       /* a b S ...: split; a b D ...: the chains' */
            hk->h_known = 1;
            hk->h_path = delta ? hk->h_pending : 1.0f;
        } else if (!delta && hk->prev_non_delta) {
            hk->h_pending = hk->d0 > 0.0f ? short_edge_h(mlt_length(p - prev_p), hk->d0) : 1.0f;
            hk->pending = hk->h_pending < 1.0f;
            hk->h_known = !hk->pending;
        }
        hk->prev_non_delta = !delta;
    }
#ifdef MLT_SPLIT_DIRECT_MNEE
    if (hk->direct && hk->n_t < (int)MLT_MANIFOLD_MAX && path_split_refraction(m, delta, wi.z, bs->wo.z)) {
        ++hk->n_t;                               /* E S* D T+ so far */
    } else {
        hk->direct = PATH_HOOK_DIRECT && !delta && hk->specular;
        hk->n_t = 0;
    }
#else
    (void)m; (void)wi;
    hk->direct = PATH_HOOK_DIRECT && !delta && hk->specular;
#endif
    if (!delta) hk->specular = 0;
    return hk->direct || !((!hk->specular && !(hk->d0 > 0.0f)) || (hk->h_known && hk->h_path >= 1.0f));
}

#include "integrators/path.h"
#include "integrators/path_pixel.h"

/* Box filter: per-pixel sums (rgb, count of finite samples), as path.cl path_trace_pixels. */
__kernel MLT_KERNEL_HINT void mlt_side_pixels(MLT_KARGS_mlt_side_pixels)
{
    SceneData sc; MLT_SCENE_INIT(sc);
    path_trace_pixel(&sc, get_global_id(0), seed, sample_base, spp, pixel_base, pixel_count, max_depth, rr_depth,
                     short_edge, out_sum, 0, n_nonfinite);
}

/* Any filter: one splat record per sample, as path.cl path_trace_records. */
__kernel MLT_KERNEL_HINT void mlt_side_records(MLT_KARGS_mlt_side_records)
{
    SceneData sc; MLT_SCENE_INIT(sc);
    path_trace_pixel(&sc, get_global_id(0), seed, sample_base, spp, pixel_base, pixel_count, max_depth, rr_depth,
                     short_edge, 0, out_rec, n_nonfinite);
}

#else
#include "integrators/bdpt.h"
#include "integrators/path_space_split.h"

#define MLT_BDPT_LENGTH_HOOK 1
#define MLT_BDPT_LENGTH_PARAMS , float short_edge
#define MLT_BDPT_LENGTH_ARGS , short_edge
#define MLT_BDPT_LENGTH_NEEDS_Q (short_edge > 0.0f)

/* The chains' share of the path cam[0 .. t) followed by light[s - 1] .. light[0]: 0 for
 * E S+ L and, with -D MLT_SPLIT_DIRECT, E S* D L or E S* D T* L (the side pass's: path_side_only), else h (1 when short_edge is 0). */
MLT_INLINE float bdpt_length_weight(const SceneData* sc, float time, const PathVertex* cam, uint t,
                                    const PathVertex* light, uint s, float short_edge)
{
    if (path_side_only(sc, time, cam, t, light, s)) return 0.0f;
    return short_edge > 0.0f ? path_short_edge_h(cam, t, light, s, short_edge) : 1.0f;
}

#include "integrators/bdpt_sample.h"

/* bdpt.cl bdpt_trace_lengths' samples, their per-length sums weighted by the hook. */
__kernel MLT_KERNEL_HINT void mlt_chain_lengths(MLT_KARGS_mlt_chain_lengths)
{
    SceneData sc; MLT_SCENE_INIT(sc);
    bdpt_trace_pixel(&sc, get_global_id(0), pixel_base, pixel_count, world, seed, sample_base, spp, max_depth,
                     rr_depth, out_cam, out_splat, 0, 0, out_len, use_importance ? importance : 0, short_edge,
                     n_nonfinite);
}
#endif
