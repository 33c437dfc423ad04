/* The primary-sample-space plug-in of the Metropolis engine (mlt/engine.h): a chain's state
 * is a point u of the unit hypercube (integrators/pss.h) in device buffers (structure of
 * arrays), read by any target function. Kernel parameters: MLT_KARGS_mlt_* (declared in
 * mltcl/device/kernel_args.py), which start with the target's. An entry file defines, before
 * including this header:
 *   MLT_TARGET_PARAMS              the target's kernel parameters: one of the declared target
 *                                  groups (MLT_PSSMLT_TARGET_PARAMS, MLT_MMLT_TARGET_PARAMS,
 *                                  MLT_TOY_TARGET_PARAMS)
 *   MLT_TARGET_SETUP               statements run once per work-item (e.g. build SceneData)
 *   MLT_TARGET_EVAL(ps, film_ptr, tag)  float3 contribution L(x) of the PSS point read via ps
 *                                  in the state space named by tag, and its film position
 *                                  (pixels) through film_ptr
 *   MLT_TARGET_TAG(i)              optional: the tag (state space) of bootstrap sample i, e.g.
 *                                  the path length of an MMLT chain; default 0. A chain keeps
 *                                  the tag of its start sample for its whole life.
 *   MLT_TARGET_DIMS(tag)           optional: how many leading PSS coordinates a state of that
 *                                  tag can read (<= n_dims; default n_dims). Only those are
 *                                  stored and perturbed; the target must never read others.
 *   MLT_TARGET_COMMIT(ps, u_cur, tag)  optional: write the accepted proposal read via ps into
 *                                  u_cur; default: all MLT_TARGET_DIMS(tag) coordinates
 *                                  (pss_commit). A target whose states read only a subset of
 *                                  them, a function M(x) of the state, may write the union
 *                                  M(x) u M(x') only (x current, x' proposed, the others kept):
 *                                  a step then moves the same coordinates forward and back,
 *                                  so it stays symmetric (and M(x) decides f(x), the others
 *                                  being uniform under the target); MMLT does (mmlt.cl).
 * The scalar target is I(x) = luminance(L(x)) (> 0 wherever L is non-zero and non-negative).
 *
 * Mutations (Kelemen et al. 2002), the kinds PSS_KIND_*: with probability p_large a large
 * step (an independent sample: every coordinate redrawn), else a small step, a symmetric
 * perturbation of every coordinate (pss_small_step4, per-dimension ranges in `steps`). Both
 * are symmetric and always apply, so the engine's acceptance is a = min(1, I(x') / I(x)).
 * Normalisation per chain, chain_norm[c] = (b_c, scale_c) (PSSMLT: (b, 1); MMLT: b of the
 * chain's path length, scale chains / chains of that length); optional large-step MIS.
 * Large steps are independent uniform samples, so their I values also estimate b (the
 * engine's large_I).
 *
 * Randomness: rng(key, chain, iteration, dim); dims >= MLT_DIM_CONTROL are the engine's own
 * (mutation choice, acceptance), never used by the target. So chain c at iteration i can be
 * replayed from (seed, c, i) and its start state. */
#ifndef MLT_PRIMARY_SAMPLE_H
#define MLT_PRIMARY_SAMPLE_H

#include "common/splat.h"

#ifndef MLT_TARGET_TAG
#define MLT_TARGET_TAG(i) 0u
#endif
#ifndef MLT_TARGET_DIMS
#define MLT_TARGET_DIMS(tag) n_dims
#endif
#ifndef MLT_TARGET_COMMIT
#define MLT_TARGET_COMMIT(ps, u_cur, tag) pss_commit((ps), (u_cur))
#endif

MLT_INLINE float mlt_sanitize(float3* L, uint* nonfinite)
{
    if (!is_finite3(*L)) { *L = (float3)(0.0f); ++*nonfinite; return 0.0f; }
    *L = fmax(*L, (float3)(0.0f));
    float I = luminance(*L);
    if (!mlt_isfinite(I)) { *L = (float3)(0.0f); ++*nonfinite; return 0.0f; }   /* overflow in the sum */
    return I > 0.0f ? I : 0.0f;
}

/* Bootstrap: n independent samples x_i (PSS points i of the bootstrap stream); I(x_i), the
 * tag, the film position and the value out (the film positions are uniform over the film:
 * the samples are a path-traced image, what a stop before the chains keeps).
 * Their weights are w_i = I(x_i) / p(x_i) with p = 1 on the unit hypercube. */
__kernel MLT_KERNEL_HINT void primary_sample_bootstrap(MLT_KARGS_primary_sample_bootstrap)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    MLT_TARGET_SETUP
    uint i = index_base + gid;
    uint tag = MLT_TARGET_TAG(i);
    (void)tag;                /* targets with one state space ignore it */
    Pss ps = pss_independent(key, i, 0u);
    float2 film;
    float3 L = MLT_TARGET_EVAL(&ps, &film, tag);
    uint bad = 0u;
    out_I[gid] = mlt_sanitize(&L, &bad);
    out_tag[gid] = tag;
    vstore2(film, gid, out_film);
    vstore3(L, gid, out_L);
}

/* Layout of u_cur: aos = 0: structure of arrays, u[dim * chains + chain] (coalesced on GPUs);
 * aos = 1: array of structures, u[chain * dims + dim] (contiguous per work-item: CPUs). */
#define MLT_PSS_STRIDE(aos, n_chains) ((aos) ? 1u : (n_chains))
#define MLT_PSS_BASE(aos, c, n_dims) ((aos) ? (c) * (n_dims) : (c))

/* Chain start: chain c takes bootstrap sample boot_index[c]; its PSS vector is recreated
 * from the bootstrap stream (no vector was stored) and evaluated again. */
__kernel MLT_KERNEL_HINT void primary_sample_init(MLT_KARGS_primary_sample_init)
{
    uint c = get_global_id(0);
    if (c >= n_chains) return;
    MLT_TARGET_SETUP
    uint tag = MLT_TARGET_TAG(boot_index[c]);
    (void)tag;
    Pss ps = pss_independent(key, boot_index[c], 0u);
    ps.n_dims = min((uint)(MLT_TARGET_DIMS(tag)), n_dims); ps.stride = MLT_PSS_STRIDE(aos, n_chains); ps.base = MLT_PSS_BASE(aos, c, n_dims);
    pss_commit(&ps, u_cur);   /* independent mode (perturb = 0): writes the bootstrap point */
    float2 film;
    float3 L = MLT_TARGET_EVAL(&ps, &film, tag);
    uint bad = 0u;
    chain_I[c] = mlt_sanitize(&L, &bad);
    chain_tag[c] = tag;
    vstore3(L, c, chain_L);
    vstore2(film, c, chain_film);
}

/* ---------------------------------------------------------------- the plug-in */
typedef struct { uint tag, dims; } PssChain;     /* the point itself stays in u_cur */

/* A proposal: large (independent) or small (perturbed around u_cur) at iteration it. */
MLT_INLINE int pss_propose(const PssChain* x, uint kind, uint key, uint chain, uint it, __global const float* u_cur,
                           uint aos, uint c, uint n_chains, uint n_dims, __global const float* steps, Pss* y)
{
    y->key = key; y->stream = chain; y->index = it; y->perturb = kind == PSS_KIND_LARGE ? 0u : 1u;
    y->u_cur = u_cur; y->stride = MLT_PSS_STRIDE(aos, n_chains); y->base = MLT_PSS_BASE(aos, c, n_dims);
    y->steps = steps; y->n_dims = x->dims;
    return 1;
}

#define MLT_PLUGIN_RUN primary_sample_run
#define MLT_PLUGIN_RUN_KARGS MLT_KARGS_primary_sample_run
#define MLT_PLUGIN_SETUP MLT_TARGET_SETUP
#define MLT_PLUGIN_KINDS 2u
#define MLT_PLUGIN_KIND_P(p) ((p)[PSS_KIND_SMALL] = 0.0f, (p)[PSS_KIND_LARGE] = p_large)
#define MLT_PLUGIN_DIM_KIND MLT_DIM_SELECT
#define MLT_PLUGIN_LARGE_KIND PSS_KIND_LARGE
#define MLT_PLUGIN_LOG_TARGET 0
#define MLT_STATE PssChain
#define MLT_PROPOSAL Pss
#define MLT_PLUGIN_LOAD(x, v, col, film) \
    ((x)->tag = chain_tag[c], (x)->dims = min((uint)(MLT_TARGET_DIMS((x)->tag)), n_dims), \
     *(v) = chain_I[c], *(col) = load3(chain_L, c), *(film) = vload2(c, chain_film), 1)
#define MLT_PLUGIN_STORE(x, v, col, film) \
    { chain_I[c] = (v); vstore3((col), c, chain_L); vstore2((film), c, chain_film); }
#define MLT_PLUGIN_PROPOSE(x, film, kind, y) \
    pss_propose((x), (kind), key, chain, it, u_cur, aos, c, n_chains, n_dims, steps, (y))
#define MLT_PLUGIN_EVAL(x, y, col, film, bad) \
    (*(col) = MLT_TARGET_EVAL((y), (film), (x)->tag), mlt_sanitize((col), (bad)))
#define MLT_PLUGIN_COMMIT(x, y) MLT_TARGET_COMMIT((y), u_cur, (x)->tag)

#include "mlt/engine.h"

#endif
