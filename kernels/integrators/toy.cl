/* Toy integrands through the same Metropolis engine (mlt/engine.h, mlt/primary_sample.h), no scene:
 *   MLT_TOY_1D:    state x = u[0] in [0,1), f(x) = MLT_TOY_EXPR_1D(x); film position (x W, 0.5)
 *   MLT_TOY_IMAGE: state (u, v, t) = (u[0] W, u[1] H, u[2]), L = MLT_TOY_EXPR(x, y, t)
 * The expressions come from the host as a generated prefix (mltcl/toy.py). */
#include "common/portable.h"
#include "common/rng.h"
#include "common/math.h"
#include "integrators/pss.h"

#ifdef MLT_TOY_1D
MLT_INLINE float3 toy_eval(const Pss* ps, uint w, uint h, float2* film)
{
    float x = pss_get(ps, 0u);
    *film = (float2)(x * (float)w, 0.5f);
    /* the random walk does not wrap (pss_small_step4 with s1 < 0): outside [0,1) f = 0 */
    float f = (x >= 0.0f && x < 1.0f) ? (MLT_TOY_EXPR_1D(x)) : 0.0f;
    return (float3)(f, f, f);
}

/* Midpoint quadrature of f over each of `bins` equal bins (n_sub points per bin): the
 * target the chains' histogram is tested against. */
__kernel MLT_KERNEL_HINT void toy1d_quadrature(MLT_KARGS_toy1d_quadrature)
{
    uint j = get_global_id(0);
    if (j >= bins) return;
    float sum = 0.0f;
    for (uint i = 0u; i < n_sub; ++i) {
        float x = ((float)j + ((float)i + 0.5f) / (float)n_sub) / (float)bins;
        sum += (MLT_TOY_EXPR_1D(x));
    }
    out[j] = sum / (float)n_sub;
}
#else
MLT_INLINE float3 toy_eval(const Pss* ps, uint w, uint h, float2* film)
{
    float x = pss_get(ps, 0u) * (float)w, y = pss_get(ps, 1u) * (float)h, t = pss_get(ps, 2u);
    *film = (float2)(x, y);
    float W = (float)w, H = (float)h;
    float v = (MLT_TOY_EXPR(x, y, t, W, H));
    return (float3)(v, v, v);
}

/* Deterministic midpoint quadrature of the same expression: per pixel n_sub x n_sub
 * positions and n_t times; the reference the Metropolis image is compared with. */
__kernel MLT_KERNEL_HINT void toy_quadrature(MLT_KARGS_toy_quadrature)
{
    uint gid = get_global_id(0);
    if (gid >= w * h) return;
    float W = (float)w, H = (float)h;
    float px = (float)(gid % w), py = (float)(gid / w);
    float sum = 0.0f;
    for (uint k = 0u; k < n_t; ++k) {
        float t = ((float)k + 0.5f) / (float)n_t;
        for (uint j = 0u; j < n_sub; ++j)
            for (uint i = 0u; i < n_sub; ++i) {
                float x = px + ((float)i + 0.5f) / (float)n_sub, y = py + ((float)j + 0.5f) / (float)n_sub;
                sum += (MLT_TOY_EXPR(x, y, t, W, H));
            }
    }
    out[gid] = sum / (float)(n_sub * n_sub * n_t);
}
#endif

#define MLT_TARGET_PARAMS MLT_TOY_TARGET_PARAMS   /* toy_w, toy_h */
#define MLT_TARGET_SETUP
#define MLT_TARGET_EVAL(ps, film, tag) toy_eval((ps), toy_w, toy_h, (film))

#include "mlt/primary_sample.h"
