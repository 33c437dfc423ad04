/* Primary sample space: every random decision of a path reads coordinate `dim` of one
 * vector u in [0,1)^D through pss_get(). The layout is fixed (pss_layout below), so a branch
 * that consumes fewer numbers never shifts later coordinates (LuxCore IDX_*, Kelemen 2002).
 *
 * Modes:
 *   independent: u[dim] = rng(key, stream, index, dim)       (path tracing, bootstrap, large steps)
 *   perturbed:   u[dim] = wrap(u_cur[dim] + delta(rng(...)))  (MLT small steps)
 * A proposal is a pure function of (u_cur, key, stream, index), so an accepted proposal is
 * written back by re-evaluating pss_get for every dimension (pss_commit). */
#ifndef MLT_PSS_H
#define MLT_PSS_H

#define PSS_FILM_X 0u
#define PSS_FILM_Y 1u
#define PSS_LENS_U 2u
#define PSS_LENS_V 3u
#define PSS_TIME   4u
#define PSS_VERTEX_BASE 5u
#define PSS_VERTEX_DIMS 7u
/* per path vertex (bounce) b, offsets from PSS_VERTEX_BASE + PSS_VERTEX_DIMS * b */
#define PSS_V_LIGHT_SEL 0u
#define PSS_V_LIGHT_U   1u
#define PSS_V_LIGHT_V   2u
#define PSS_V_LOBE      3u
#define PSS_V_BSDF_U    4u
#define PSS_V_BSDF_V    5u
#define PSS_V_RR        6u
#define PSS_DIMS(max_depth) (PSS_VERTEX_BASE + PSS_VERTEX_DIMS * (max_depth))

typedef struct {
    uint key, stream, index;
    uint perturb;                     /* 0: independent, 1: small step around u_cur */
    __global const float* u_cur;      /* SoA: u_cur[dim * stride + chain] */
    uint stride, chain;
    __global const float* steps;      /* per dim (s1, s2): s1 > 0 exponential (Kelemen), s1 == 0 uniform +-s2 */
    uint n_dims;
} Pss;

MLT_INLINE Pss pss_independent(uint key, uint stream, uint index)
{
    Pss p;
    p.key = key; p.stream = stream; p.index = index; p.perturb = 0u;
    p.u_cur = 0; p.stride = 0u; p.chain = 0u; p.steps = 0; p.n_dims = 0xffffffffu;
    return p;
}

/* Kelemen et al. 2002, sec. 4: symmetric perturbation with an exponential step-size
 * distribution in [s1, s2] (s1 > 0), or uniform in [-s2, s2] (s1 == 0), wrapped onto [0,1).
 * A value that rounds to exactly 1 is mapped to 0 (LuxCore and Tungsten do the same).
 * s1 < 0: uniform in [-s2, s2] WITHOUT wrapping (a random walk on the interval; the target
 * must return 0 outside [0,1), so such proposals are rejected: still symmetric). */
MLT_INLINE float pss_small_step(float u, float xi, float s1, float s2)
{
    float d;
    if (s1 < 0.0f) return u + s2 * (2.0f * xi - 1.0f);
    if (s1 > 0.0f) {
        float sgn = xi < 0.5f ? 1.0f : -1.0f;
        float x = xi < 0.5f ? 2.0f * xi : 2.0f * xi - 1.0f;
        d = sgn * s2 * exp(-log(s2 / s1) * x);
    } else {
        d = s2 * (2.0f * xi - 1.0f);
    }
    float v = u + d;
    v -= floor(v);
    return v < 1.0f ? v : 0.0f;
}

MLT_INLINE float pss_get(const Pss* p, uint dim)
{
    float xi = rng_float(p->key, p->stream, p->index, dim);
    if (!p->perturb || dim >= p->n_dims) return xi;
    float u = p->u_cur[dim * p->stride + p->chain];
    return pss_small_step(u, xi, p->steps[2 * dim], p->steps[2 * dim + 1]);
}

MLT_INLINE float2 pss_get2(const Pss* p, uint dim) { return (float2)(pss_get(p, dim), pss_get(p, dim + 1u)); }

#endif
