/* The Metropolis engine: one chain per work-item, chain state in device buffers (structure
 * of arrays), any target function. Kernel parameters: MLT_KARGS_mlt_* (declared in
 * mltcl/device/kernel_args.py), which start with the target's. An entry file defines, before
 * including this header:
 *   MLT_TARGET_PARAMS              the target's kernel parameters: one of the declared target
 *                                  groups (MLT_PSSMLT_TARGET_PARAMS, MLT_TOY_TARGET_PARAMS)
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
 * Mutations (Kelemen et al. 2002): with probability p_large an independent sample ("large
 * step": every coordinate redrawn), else a symmetric perturbation of every coordinate
 * (pss_small_step4, per-dimension ranges in `steps`). Both proposals are symmetric, so the
 * acceptance probability is a = min(1, I(x') / I(x)). Each proposal records both states,
 * x with weight 1 - a and x' with weight a (expected-value splatting, Veach 1997 sec. 11.5),
 * with the current state's weight accumulated lazily and flushed when the state changes.
 * Optional Kelemen large-step MIS: weights (a + [large]) / (I/b + p_large).
 * Normalisation per chain, chain_norm[c] = (b_c, scale_c): mass = scale_c w L / (I/b_c + p_mis)
 * (PSSMLT: (b, 1); MMLT: b of the chain's path length, scale chains / chains of that length).
 * Large steps are independent uniform samples, so their I values also estimate b; their
 * per-launch sum is returned in large_I (the host refines b with it).
 *
 * Randomness: rng(key, chain, iteration, dim); dims >= MLT_DIM_CONTROL are the engine's own
 * (mutation choice, acceptance), never used by the target. So chain c at iteration i can be
 * replayed from (seed, c, i) and its start state. */
#ifndef MLT_ENGINE_H
#define MLT_ENGINE_H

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

/* MLT_DIM_SELECT / MLT_DIM_ACCEPT and the MLT_NCOUNT counters per chain (MLT_COUNT_*:
 * proposed/accepted large, proposed/accepted small, zero I', non-finite): common/constants.h */

MLT_INLINE float mlt_sanitize(float3* L, uint* nonfinite)
{
    if (!is_finite3(*L)) { *L = (float3)(0.0f); ++*nonfinite; return 0.0f; }
    *L = fmax(*L, (float3)(0.0f));
    float I = luminance(*L);
    if (!mlt_isfinite(I)) { *L = (float3)(0.0f); ++*nonfinite; return 0.0f; }   /* overflow in the sum */
    return I > 0.0f ? I : 0.0f;
}

/* Bootstrap: n independent samples x_i (PSS points i of the bootstrap stream); I(x_i) out.
 * Their weights are w_i = I(x_i) / p(x_i) with p = 1 on the unit hypercube. */
__kernel MLT_KERNEL_HINT void mlt_bootstrap(MLT_KARGS_mlt_bootstrap)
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
}

/* Chain start: chain c takes bootstrap sample boot_index[c]; its PSS vector is recreated
 * from the bootstrap stream (no vector was stored) and evaluated again. */
/* Layout of u_cur: aos = 0: structure of arrays, u[dim * chains + chain] (coalesced on GPUs);
 * aos = 1: array of structures, u[chain * dims + dim] (contiguous per work-item: CPUs). */
#define MLT_PSS_STRIDE(aos, n_chains) ((aos) ? 1u : (n_chains))
#define MLT_PSS_BASE(aos, c, n_dims) ((aos) ? (c) * (n_dims) : (c))

__kernel MLT_KERNEL_HINT void mlt_init_chains(MLT_KARGS_mlt_init_chains)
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

/* Advance every chain by n_iter iterations, starting at global iteration iter_base.
 * Records: (2 n_iter + 1) splat slots per chain (common/splat.h); unused slots are empty.
 * Mass = scale_c * weight * L / (I / b_c + pl_mis), pl_mis = p_large with MIS, else 0. */
__kernel MLT_KERNEL_HINT void mlt_run(MLT_KARGS_mlt_run)
{
    uint c = get_global_id(0);
    if (c >= n_chains) return;
    MLT_TARGET_SETUP
    uint chain = chain_offset + c;
    __global float* my_rec = splat_chain_records(rec, c, n_iter);

    float I = chain_I[c];
    float3 L = load3(chain_L, c);
    float2 film = vload2(c, chain_film);
    uint tag = chain_tag[c];
    (void)tag;
    uint tag_dims = min((uint)(MLT_TARGET_DIMS(tag)), n_dims);
    float2 norm = vload2(c, chain_norm);
    float pl_mis = use_mis ? p_large : 0.0f;
    float inv_b = 1.0f / norm.x, scale = norm.y;
    float w_cur = 0.0f;       /* lazily accumulated weight of the current state */
    float large_sum = 0.0f;   /* sum of I over this launch's large steps (refines b on the host) */
    uint cnt[MLT_NCOUNT];
    for (uint k = 0u; k < MLT_NCOUNT; ++k) cnt[k] = counters[MLT_NCOUNT * c + k];

    for (uint i = 0u; i < n_iter; ++i) {
        uint it = iter_base + i;
        int large = rng_float(key, chain, it, MLT_DIM_SELECT) < p_large;
        Pss ps;
        ps.key = key; ps.stream = chain; ps.index = it; ps.perturb = large ? 0u : 1u;
        ps.u_cur = u_cur; ps.stride = MLT_PSS_STRIDE(aos, n_chains); ps.base = MLT_PSS_BASE(aos, c, n_dims);
        ps.steps = steps; ps.n_dims = tag_dims;
        float2 film_p;
        float3 L_p = MLT_TARGET_EVAL(&ps, &film_p, tag);
        float I_p = mlt_sanitize(&L_p, &cnt[MLT_COUNT_NONFINITE_PROPOSALS]);
        if (I_p == 0.0f) ++cnt[MLT_COUNT_ZERO_PROPOSALS];
        cnt[large ? MLT_COUNT_PROPOSED_LARGE : MLT_COUNT_PROPOSED_SMALL] += 1u;
        if (large) large_sum += I_p;
        float a = I > 0.0f ? mlt_fmin(1.0f, I_p / I) : 1.0f;

        w_cur += 1.0f - a;
        float w_p = a + (use_mis && large ? 1.0f : 0.0f);
        if (rng_float(key, chain, it, MLT_DIM_ACCEPT) < a) {
            /* accept: flush the old state, the proposal becomes current */
            if (w_cur > 0.0f && I > 0.0f) splat_write(my_rec, 2u * i, film, L * (scale * w_cur / (I * inv_b + pl_mis)));
            MLT_TARGET_COMMIT(&ps, u_cur, tag);
            I = I_p; L = L_p; film = film_p; w_cur = w_p;
            cnt[large ? MLT_COUNT_ACCEPTED_LARGE : MLT_COUNT_ACCEPTED_SMALL] += 1u;
        } else if (w_p > 0.0f && I_p > 0.0f) {
            splat_write(my_rec, 2u * i + 1u, film_p, L_p * (scale * w_p / (I_p * inv_b + pl_mis)));
        }
    }
    if (w_cur > 0.0f && I > 0.0f) splat_write(my_rec, 2u * n_iter, film, L * (scale * w_cur / (I * inv_b + pl_mis)));
    chain_I[c] = I;
    vstore3(L, c, chain_L);
    vstore2(film, c, chain_film);
    for (uint k = 0u; k < MLT_NCOUNT; ++k) counters[MLT_NCOUNT * c + k] = cnt[k];
    large_I[c] = large_sum;
}

#endif
