/* The Metropolis engine: the one Metropolis-Hastings loop of every Markov-chain integrator.
 * One chain per work-item; the chains' state lives in device buffers between launches.
 *
 * The engine owns: the choice of the mutation kind, the acceptance, the expected-value
 * splats (Veach 1997 sec. 11.5: each proposal records the current state x with weight 1 - a
 * and the proposal y with weight a, the current state's weight accumulated lazily and
 * flushed when the state changes; 2 n_iter + 1 record slots per chain, common/splat.h), the
 * per-chain normalisation chain_norm[c] = (b, scale), the large steps' sum of f (which
 * refines b on the host) and one counter table per chain, kind x MLT_COUNT_* (proposed,
 * accepted, not applicable, f = 0, non-finite; MLT_CSTRIDE per kind, MLT_NCOUNT per chain,
 * declared in mltcl/device/constants.py).
 *
 * Kinds: kind 0 is "the rest" (probability 1 - p_1 - ... - p_{K-1}, always applies); kind k
 * >= 1 has probability p_k where it applies to the current state x. Kind k is picked with
 * probability p_k / norm(x), norm(x) the sum of p over the kinds that apply (no proposal is
 * spent on a kind that cannot apply), so T(x -> y) carries 1 / norm(x) and the acceptance
 * the ratio norm(x) / norm(y). The choice reads rng(key, chain, it, MLT_PLUGIN_DIM_KIND), the
 * acceptance rng(key, chain, it, MLT_DIM_ACCEPT); every other number is the plug-in's.
 *
 * Acceptance, a = min(1, I(y) T(y -> x) / (I(x) T(x -> y))):
 *   MLT_PLUGIN_LOG_TARGET 1: the target is held as log I and the plug-in gives
 *     log T(y -> x) - log T(x -> y); eval's colour is f / I, mass = b w colour.
 *   MLT_PLUGIN_LOG_TARGET 0: the target is I itself and the proposals are symmetric (T
 *     cancels, the kinds always apply), a = min(1, I(y) / I(x)) as a ratio (the log form rounds
 *     differently); eval's colour is f, mass = scale w f / (I / b + p_mis), p_mis = p_large
 *     with Kelemen's large-step MIS (weights (a + [large]) / (I / b + p_large)), else 0.
 *
 * A plug-in defines, before including this file:
 *   MLT_PLUGIN_RUN, MLT_PLUGIN_RUN_KARGS   the run kernel's name and parameters (declared in
 *       mltcl/device/kernel_args.py); they include n_chains, chain_offset, key, iter_base,
 *       n_iter, chain_norm, rec and counters (and large_I, use_mis with a large kind)
 *   MLT_PLUGIN_SETUP                       statements run once per work-item
 *   MLT_PLUGIN_KINDS                       K, at most MLT_MAX_KINDS
 *   MLT_PLUGIN_KIND_P(p)                   fills float p[K] (p[0] unused) from its parameters
 *   MLT_PLUGIN_DIM_KIND                    the random dim the kind choice reads
 *   MLT_PLUGIN_LARGE_KIND                  optional: the kind that is an independent sample
 *   MLT_PLUGIN_LOG_TARGET                  0 or 1 (above)
 *   MLT_STATE, MLT_PROPOSAL                the chain's state type, a proposal's type
 *   MLT_PLUGIN_LOAD(x, v, col, film)       chain c's state into *x, its target, colour and
 *                                          film position; 0: the chain has no state (it
 *                                          records nothing and keeps its buffers)
 *   MLT_PLUGIN_STORE(x, v, col, film)      back into chain c's buffers
 *   MLT_PLUGIN_APPLIES(x)                  bit k: kind k >= 1 applies to *x (log target only)
 *   MLT_PLUGIN_PROPOSE(x, film, kind, y)   y from x by mutation `kind` at iteration it; 0:
 *                                          it made no state
 *   MLT_PLUGIN_EVAL(x, y, col, film, bad)  target of *y (0 or -inf for f = 0), colour, film
 *                                          position; ++*bad when f was not finite
 *   MLT_PLUGIN_LOG_T(kind, x, y)           log T(y -> x) - log T(x -> y), the kinds' choice
 *                                          apart (log target only)
 *   MLT_PLUGIN_COMMIT(x, y)                y becomes the chain's state
 *   MLT_PLUGIN_WEIGH(x, y, a)              optional: sees each proposal's a
 *   MLT_PLUGIN_FINISH                      optional: statements at the end of a launch
 * The macros may read the kernel's parameters and the engine's c (work-item), chain (global
 * chain index) and it (global iteration). Each include makes one run kernel and undefines
 * the plug-in's macros, so one program may hold several plug-ins (the kernel assembler,
 * mltcl/device/program.py, inlines this file at every include). */
#pragma mltcl_each_include
#ifndef MLT_ENGINE_H
#define MLT_ENGINE_H

#include "common/splat.h"

/* norm(x): the sum of p over the kinds that apply (bit k of applies; kind 0 always). */
MLT_INLINE float mlt_kind_norm(uint applies, const float* p, uint n_kinds)
{
    float rest = 1.0f;
    for (uint k = 1u; k < n_kinds; ++k) rest -= p[k];
    float norm = mlt_fmax(rest, 0.0f);
    for (uint k = 1u; k < n_kinds; ++k)
        if ((applies >> k) & 1u) norm += p[k];
    return norm;
}

/* The kind u in [0, 1) picks among those that apply (norm = mlt_kind_norm(applies) > 0);
 * with no rest (p_1 + ... >= 1) a u that round-off carries past them gives the last one. */
MLT_INLINE uint mlt_pick_kind(uint applies, const float* p, uint n_kinds, float norm, float u)
{
    float t = u * norm, rest = 1.0f;
    for (uint k = 1u; k < n_kinds; ++k) rest -= p[k];
    uint last = 0u;
    for (uint k = 1u; k < n_kinds; ++k) {
        if (!((applies >> k) & 1u) || !(p[k] > 0.0f)) continue;
        if (t < p[k]) return k;
        t -= p[k];
        last = k;
    }
    return !(rest > 0.0f) ? last : 0u;
}

/* The kind u picks by the declared probabilities alone (a state no kind applies to: the
 * proposal then fails as not applicable). */
MLT_INLINE uint mlt_pick_kind_any(const float* p, uint n_kinds, float u)
{
    float acc = 0.0f;
    for (uint k = 1u; k < n_kinds; ++k) {
        acc += p[k];
        if (u < acc) return k;
    }
    return 0u;
}

#endif   /* MLT_ENGINE_H */

#ifndef MLT_PLUGIN_WEIGH
#define MLT_PLUGIN_WEIGH(x, y, a)
#endif
#ifndef MLT_PLUGIN_FINISH
#define MLT_PLUGIN_FINISH
#endif

#if MLT_PLUGIN_LOG_TARGET
#define MLT_TARGET_ZERO (-INFINITY)
#define MLT_TARGET_POSITIVE(v) ((v) > -INFINITY)
/* mass = b w colour (colour = f / I) */
#define MLT_MASS(col, v, w) ((col) * (norm.x * (w)))
#else
#define MLT_TARGET_ZERO 0.0f
#define MLT_TARGET_POSITIVE(v) ((v) > 0.0f)
#define MLT_MASS(col, v, w) ((col) * (norm.y * (w) / ((v) * inv_b + pl_mis)))
#endif

/* Advance every chain n_iter iterations from global iteration iter_base. */
__kernel MLT_KERNEL_HINT void MLT_PLUGIN_RUN(MLT_PLUGIN_RUN_KARGS)
{
    uint c = get_global_id(0);
    if (c >= n_chains) return;
    MLT_PLUGIN_SETUP
    uint chain = chain_offset + c;
    __global float* my_rec = splat_chain_records(rec, c, n_iter);
    MLT_STATE x;
    float v_x;
    float3 col_x;
    float2 film_x;
    if (!MLT_PLUGIN_LOAD(&x, &v_x, &col_x, &film_x)) return;
    float2 norm = vload2(c, chain_norm);
#if !MLT_PLUGIN_LOG_TARGET
    float inv_b = 1.0f / norm.x;
#endif
#ifdef MLT_PLUGIN_LARGE_KIND
    float pl_mis = use_mis ? p_large : 0.0f;
    float large_sum = 0.0f;   /* sum of I over this launch's large steps (refines b on the host) */
#else
    float pl_mis = 0.0f;
#endif
    (void)pl_mis;
    float p[MLT_PLUGIN_KINDS];
    MLT_PLUGIN_KIND_P(p);
    uint cnt[MLT_NCOUNT];
    for (uint q = 0u; q < MLT_NCOUNT; ++q) cnt[q] = counters[MLT_NCOUNT * c + q];
    float w_cur = 0.0f;       /* lazily accumulated weight of the current state */
#if MLT_PLUGIN_LOG_TARGET
    uint applies_x = MLT_PLUGIN_APPLIES(&x);
#else
    uint applies_x = 0xffffffffu;
#endif
    float norm_x = mlt_kind_norm(applies_x, p, MLT_PLUGIN_KINDS);

    for (uint step = 0u; step < n_iter; ++step) {
        uint it = iter_base + step;
        float u_kind = rng_float(key, chain, it, MLT_PLUGIN_DIM_KIND);
        uint kind = norm_x > 0.0f ? mlt_pick_kind(applies_x, p, MLT_PLUGIN_KINDS, norm_x, u_kind)
                                  : mlt_pick_kind_any(p, MLT_PLUGIN_KINDS, u_kind);
        uint* kc = cnt + MLT_CSTRIDE * kind;
        kc[MLT_COUNT_PROPOSED] += 1u;
        MLT_PROPOSAL y;
        float v_y = MLT_TARGET_ZERO, a = 0.0f, norm_y = norm_x;
        float3 col_y = (float3)(0.0f);
        float2 film_y = (float2)(0.0f);
        uint applies_y = applies_x;
        if (!MLT_PLUGIN_PROPOSE(&x, film_x, kind, &y)) {
            kc[MLT_COUNT_NOT_APPLICABLE] += 1u;
        } else {
            v_y = MLT_PLUGIN_EVAL(&x, &y, &col_y, &film_y, &kc[MLT_COUNT_NONFINITE]);
            if (!MLT_TARGET_POSITIVE(v_y)) kc[MLT_COUNT_ZERO] += 1u;
#if MLT_PLUGIN_LOG_TARGET
            if (MLT_TARGET_POSITIVE(v_y)) {
                float log_t = MLT_PLUGIN_LOG_T(kind, &x, &y);
                applies_y = MLT_PLUGIN_APPLIES(&y);
                norm_y = mlt_kind_norm(applies_y, p, MLT_PLUGIN_KINDS);
                log_t += log(norm_x) - log(norm_y);             /* the kinds' choice */
                float log_r = v_y - v_x + log_t;
                a = v_x == -INFINITY ? 1.0f : log_r >= 0.0f ? 1.0f : isnan(log_r) ? 0.0f : exp(log_r);
            }
#else
            a = v_x > 0.0f ? mlt_fmin(1.0f, v_y / v_x) : 1.0f;
#endif
        }
        float w_p = a;
#ifdef MLT_PLUGIN_LARGE_KIND
        if (kind == MLT_PLUGIN_LARGE_KIND) {
            large_sum += v_y;
            if (use_mis) w_p += 1.0f;
        }
#endif
        w_cur += 1.0f - a;
        MLT_PLUGIN_WEIGH(&x, &y, a);
        if (a > 0.0f && rng_float(key, chain, it, MLT_DIM_ACCEPT) < a) {
            /* accept: flush the old state, the proposal becomes current */
            if (w_cur > 0.0f && MLT_TARGET_POSITIVE(v_x)) splat_write(my_rec, 2u * step, film_x, MLT_MASS(col_x, v_x, w_cur));
            MLT_PLUGIN_COMMIT(&x, &y);
            v_x = v_y; col_x = col_y; film_x = film_y; applies_x = applies_y; norm_x = norm_y;
            w_cur = w_p;
            kc[MLT_COUNT_ACCEPTED] += 1u;
        } else if (w_p > 0.0f && MLT_TARGET_POSITIVE(v_y)) {
            splat_write(my_rec, 2u * step + 1u, film_y, MLT_MASS(col_y, v_y, w_p));
        }
    }
    if (w_cur > 0.0f && MLT_TARGET_POSITIVE(v_x)) splat_write(my_rec, 2u * n_iter, film_x, MLT_MASS(col_x, v_x, w_cur));
    MLT_PLUGIN_STORE(&x, v_x, col_x, film_x);
    for (uint q = 0u; q < MLT_NCOUNT; ++q) counters[MLT_NCOUNT * c + q] = cnt[q];
#ifdef MLT_PLUGIN_LARGE_KIND
    large_I[c] = large_sum;
#endif
    MLT_PLUGIN_FINISH
}

#undef MLT_TARGET_ZERO
#undef MLT_TARGET_POSITIVE
#undef MLT_MASS
#undef MLT_PLUGIN_RUN
#undef MLT_PLUGIN_RUN_KARGS
#undef MLT_PLUGIN_SETUP
#undef MLT_PLUGIN_KINDS
#undef MLT_PLUGIN_KIND_P
#undef MLT_PLUGIN_DIM_KIND
#undef MLT_PLUGIN_LARGE_KIND
#undef MLT_PLUGIN_LOG_TARGET
#undef MLT_STATE
#undef MLT_PROPOSAL
#undef MLT_PLUGIN_LOAD
#undef MLT_PLUGIN_STORE
#undef MLT_PLUGIN_APPLIES
#undef MLT_PLUGIN_PROPOSE
#undef MLT_PLUGIN_EVAL
#undef MLT_PLUGIN_LOG_T
#undef MLT_PLUGIN_COMMIT
#undef MLT_PLUGIN_WEIGH
#undef MLT_PLUGIN_FINISH
