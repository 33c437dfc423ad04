/* Primary sample space: every random decision of a path reads coordinate `dim` of one
 * vector u in [0,1)^D through pss_get(). The layout is fixed (pss_layout below), so a branch
 * that consumes fewer numbers never shifts later coordinates (LuxCore IDX_*, Kelemen 2002).
 *
 * Modes:
 *   independent: u[dim] = rng(key, stream, index, dim)       (path tracing, bootstrap, large steps)
 *   perturbed:   u[dim] = wrap(u_cur[dim] + delta(rng(...)))  (MLT small steps)
 * A proposal is a pure function of (u_cur, key, stream, index), so an accepted proposal is
 * written back by re-evaluating pss_get for every dimension (pss_commit), or for those the
 * current and the proposed state can read (mlt_engine.h MLT_TARGET_COMMIT). */
#ifndef MLT_PSS_H
#define MLT_PSS_H

/* The layout (common/constants.h, declared in mltcl/device/constants.py): PSS_FILM_X/Y,
 * PSS_LENS_U/V, PSS_TIME, then per path vertex (bounce) b the offsets PSS_V_* from
 * PSS_VERTEX_BASE + PSS_VERTEX_DIMS * b. */
/* dimensions stored for a depth: mltcl/integrators/pssmlt.py pss_dims() */

typedef struct {
    uint key, stream, index;
    uint perturb;                     /* 0: independent, 1: small step around u_cur */
    __global const float* u_cur;      /* this chain's coordinate dim is u_cur[base + dim * stride] */
    uint stride, base;                /* SoA (GPU): stride = chains, base = chain; AoS (CPU): 1, chain * dims */
    __global const float* steps;      /* per dim (lr, s2), see pss_small_step */
    uint n_dims;
} Pss;

MLT_INLINE Pss pss_independent(uint key, uint stream, uint index)
{
    Pss p;
    p.key = key; p.stream = stream; p.index = index; p.perturb = 0u;
    p.u_cur = 0; p.stride = 0u; p.base = 0u; p.steps = 0; p.n_dims = 0xffffffffu;
    return p;
}

/* Kelemen et al. 2002, sec. 4: symmetric perturbation of one coordinate, wrapped onto
 * [0,1); a value that rounds to exactly 1 is mapped to 0 (LuxCore and Tungsten do the same).
 * Per-dimension parameters (lr, s2), prepared on the host (mltcl/integrators/mlt_engine.py):
 *   lr > 0:  exponential step size in [s2 e^-lr, s2] (lr = log(s2 / s1)), random sign
 *   lr == 0: uniform step in [-s2, s2]
 *   lr < 0:  uniform step in [-s2, s2] WITHOUT wrapping (a random walk on the interval;
 *            the target must be 0 outside [0,1), so such proposals are rejected). */
MLT_INLINE float pss_small_step(float u, float xi, float lr, float s2)
{
    if (lr < 0.0f) return u + s2 * (2.0f * xi - 1.0f);
    float d;
    if (lr > 0.0f) {
        float x = xi < 0.5f ? 2.0f * xi : 2.0f * xi - 1.0f;
        d = (xi < 0.5f ? s2 : -s2) * mlt_exp_neg(lr * x);
    } else {
        d = s2 * (2.0f * xi - 1.0f);
    }
    float v = u + d;
    v -= mlt_floor(v);
    return v < 1.0f ? v : 0.0f;
}

MLT_INLINE float pss_value(const Pss* p, uint dim, float xi)
{
    if (!p->perturb || dim >= p->n_dims) return xi;
    return pss_small_step(p->u_cur[p->base + dim * p->stride], xi, p->steps[2 * dim], p->steps[2 * dim + 1]);
}

/* Coordinate dim of the point described by p. Random numbers come four per hash
 * (rng_float4, group dim / 4). */
MLT_INLINE float pss_get(const Pss* p, uint dim)
{
    return pss_value(p, dim, float4_get(rng_float4(p->key, p->stream, p->index, dim >> 2), dim & 3u));
}

/* Write the proposal described by p into u_cur for dimensions [d0, d1) (after acceptance):
 * one hash per four coordinates. Each coordinate only reads its own old value. */
MLT_INLINE void pss_commit_range(const Pss* p, __global float* u_cur, uint d0, uint d1)
{
    for (uint g = d0 >> 2; 4u * g < d1; ++g) {
        float4 h = rng_float4(p->key, p->stream, p->index, g);
        for (uint j = 0u; j < 4u; ++j) {
            uint d = 4u * g + j;
            if (d >= d0 && d < d1) u_cur[p->base + d * p->stride] = pss_value(p, d, float4_get(h, j));
        }
    }
}

/* The same for every dimension of the state (p->n_dims). */
MLT_INLINE void pss_commit(const Pss* p, __global float* u_cur) { pss_commit_range(p, u_cur, 0u, p->n_dims); }

MLT_INLINE float2 pss_get2(const Pss* p, uint dim) { return (float2)(pss_get(p, dim), pss_get(p, dim + 1u)); }

/* Coordinates dim0 .. dim0 + n - 1 (n <= 13, so at most four groups) into out[0 .. n-1]:
 * the same values as pss_get, with the hashes of all the groups involved computed together
 * (rng_float4_x4) instead of one per coordinate (a path vertex reads 7 coordinates). */
MLT_INLINE void pss_get_n(const Pss* p, uint dim0, uint n, float* out)
{
    uint g0 = dim0 >> 2;
    float hv[16];
    rng_float4_x4(p->key, p->stream, p->index, g0, hv);
    for (uint i = 0u; i < n; ++i) out[i] = pss_value(p, dim0 + i, hv[dim0 + i - 4u * g0]);
}

#endif
