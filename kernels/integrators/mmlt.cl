/* Multiplexed Metropolis light transport over BDPT (integrators/mmlt.h): its target on the
 * primary-sample plug-in of the engine (mlt/primary_sample.h), the candidate pool and the
 * chain starts from it. */
#include "integrators/mmlt.h"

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
#define MLT_TARGET_SETUP MMLT_SETUP
#define MLT_TARGET_TAG(i) MMLT_TAG(i)
#define MLT_TARGET_DIMS(tag) mmlt_dims(tag)
#define MLT_TARGET_COMMIT(ps, u_cur, tag) mmlt_commit((ps), (u_cur), (tag))
#define MLT_TARGET_EVAL(ps, film, tag) mmlt_sample(&sc, (ps), world, (tag), film_scale, (film))

#include "mlt/primary_sample.h"

/* Every strategy of one point of length k at once (the candidate pool, mmlt_pool): one
 * camera subpath of k + 1 vertices and one light subpath of k, each strategy connecting
 * their prefixes. A prefix is the subpath mmlt_strategy traces for that strategy (no
 * Russian roulette; the connection and its MIS weight overwrite, then restore, what tracing
 * further changed at the connected vertices), so out[s] is f_k at this point with the
 * strategy coordinate in stratum s, bit for bit. out[s] for s >= n_strat: 0. With rec (not
 * 0), splat record s of the point is strategy s's MIS-weighted contribution at its film
 * position (empty for none): the pool's BDPT image of paths of length k. */
MLT_INLINE void mmlt_all_strategies(const SceneData* sc, const Pss* ps, float4 world, uint k, float2 film_scale,
                                    __global float* out, __global float* rec)
{
    for (uint s = 0u; s <= (uint)MLT_BDPT_MAX_DEPTH; ++s) {
        out[s] = 0.0f;
        if (rec) splat_clear(rec, s);
    }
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
        if (rec) splat_write(rec, s, film_s, L / (float)n_strat);
    }
}

/* The candidate pool: point i of the bootstrap stream (length depth_lo + i mod n_depths)
 * with every strategy s: out_f[(MLT_BDPT_MAX_DEPTH + 1) i + s] = f_k (0 for no strategy);
 * records != 0: each strategy's splat record in out_rec, in the same slots. */
__kernel MLT_KERNEL_HINT void mmlt_pool(MLT_KARGS_mmlt_pool)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    MLT_TARGET_SETUP
    uint i = index_base + gid;
    Pss ps = pss_independent(key, i, 0u);
    size_t slot = (size_t)((uint)MLT_BDPT_MAX_DEPTH + 1u) * gid;
    mmlt_all_strategies(&sc, &ps, world, MLT_TARGET_TAG(i), film_scale, out_f + slot,
                        records ? out_rec + (size_t)MLT_SPLAT_FLOATS * slot : 0);
}

/* Chain start from candidate (i, s), candidate[c] = (MLT_BDPT_MAX_DEPTH + 1) i + s: point i
 * of the bootstrap stream with its strategy coordinate moved into stratum s (its position
 * within the stratum kept), evaluated again (primary_sample_init for candidates). */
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
