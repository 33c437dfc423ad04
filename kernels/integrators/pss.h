/* Primary sample space: every random decision of a path reads coordinate `dim` of one
 * vector u in [0,1)^D through pss_get(). The layout is fixed (pss_layout below), so a branch
 * that consumes fewer numbers never shifts later coordinates (LuxCore IDX_*, Kelemen 2002).
 *
 * Modes:
 *   independent: u[dim] = rng(key, stream, index, dim)       (path tracing, bootstrap, large steps)
 *   perturbed:   u[dim] = wrap(u_cur[dim] + delta(rng(...)))  (MLT small steps)
 * A proposal is a pure function of (u_cur, key, stream, index), so an accepted proposal is
 * written back by re-evaluating pss_get for every dimension (pss_commit), or for those the
 * current and the proposed state can read (mlt/primary_sample.h MLT_TARGET_COMMIT). */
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
    __global const float* steps;      /* per dim (lr, s2), see pss_small_step4 */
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
 * Per-dimension parameters (lr, s2), prepared on the host (mltcl/integrators/primary_sample.py):
 *   lr > 0:  exponential step size in [s2 e^-lr, s2] (lr = log(s2 / s1)), random sign
 *   lr == 0: uniform step in [-s2, s2]
 *   lr < 0:  uniform step in [-s2, s2] WITHOUT wrapping (a random walk on the interval;
 *            the target must be 0 outside [0,1), so such proposals are rejected). */
MLT_INLINE float4 pss_small_step4(float4 u, float4 xi, float4 lr, float4 s2)
{
    int4 lo = xi < (float4)(0.5f);
    float4 x = lo ? 2.0f * xi : 2.0f * xi - 1.0f;
    float4 d_exp = (lo ? s2 : -s2) * mlt_exp_neg4(lr * x);
    float4 d_unif = s2 * (2.0f * xi - 1.0f);
    float4 v = u + (lr > (float4)(0.0f) ? d_exp : d_unif);
    v -= mlt_floor4(v);
    v = v < (float4)(1.0f) ? v : (float4)(0.0f);
    return lr < (float4)(0.0f) ? u + d_unif : v;
}

/* The coordinates 4 g .. 4 g + 3 of the point described by p, from their random numbers xi
 * (one hash, rng_float4): four small steps at once. */
MLT_INLINE float4 pss_value4(const Pss* p, uint g, float4 xi)
{
    uint d0 = 4u * g;
    if (!p->perturb || d0 >= p->n_dims) return xi;
    uint4 d = (uint4)(d0) + (uint4)(0u, 1u, 2u, 3u);
    int4 in = convert_int4(d) < (int4)((int)p->n_dims);      /* others: independent (xi) */
    uint4 di = in ? d : (uint4)(d0);                         /* a coordinate the state has */
    float4 u = (float4)(p->u_cur[p->base + di.x * p->stride], p->u_cur[p->base + di.y * p->stride],
                        p->u_cur[p->base + di.z * p->stride], p->u_cur[p->base + di.w * p->stride]);
    float4 lr = (float4)(p->steps[2u * di.x], p->steps[2u * di.y], p->steps[2u * di.z], p->steps[2u * di.w]);
    float4 s2 = (float4)(p->steps[2u * di.x + 1u], p->steps[2u * di.y + 1u], p->steps[2u * di.z + 1u],
                         p->steps[2u * di.w + 1u]);
    return in ? pss_small_step4(u, xi, lr, s2) : xi;
}

/* Coordinate dim of the point described by p. Random numbers come four per hash
 * (rng_float4, group dim / 4). */
MLT_INLINE float pss_get(const Pss* p, uint dim)
{
    uint g = dim >> 2;
    return float4_get(pss_value4(p, g, rng_float4(p->key, p->stream, p->index, g)), dim & 3u);
}

/* Write the proposal described by p into u_cur for dimensions [d0, d1) (after acceptance):
 * one hash per four coordinates. Each coordinate only reads its own old value. */
MLT_INLINE void pss_commit_range(const Pss* p, __global float* u_cur, uint d0, uint d1)
{
    for (uint g = d0 >> 2; 4u * g < d1; ++g) {
        float4 v = pss_value4(p, g, rng_float4(p->key, p->stream, p->index, g));
        for (uint j = 0u; j < 4u; ++j) {
            uint d = 4u * g + j;
            if (d >= d0 && d < d1) u_cur[p->base + d * p->stride] = float4_get(v, j);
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
    uint g0 = dim0 >> 2, g1 = (dim0 + n + 3u) >> 2;
    float hv[16];
    rng_float4_x4(p->key, p->stream, p->index, g0, hv);
    if (!p->perturb) {           /* independent: the hashes are the values (pss_value4) */
        for (uint i = 0u; i < n; ++i) out[i] = hv[dim0 + i - 4u * g0];
        return;
    }
    for (uint g = g0; g < g1; ++g) {
        uint j = 4u * (g - g0);
        float4 v = pss_value4(p, g, (float4)(hv[j], hv[j + 1u], hv[j + 2u], hv[j + 3u]));
        hv[j] = v.x; hv[j + 1u] = v.y; hv[j + 2u] = v.z; hv[j + 3u] = v.w;
    }
    for (uint i = 0u; i < n; ++i) out[i] = hv[dim0 + i - 4u * g0];
}

#endif
