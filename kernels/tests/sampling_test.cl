/* Test wrappers for common/sampling.h and common/rng.h (tests/unit/test_sampling.py). */
#include "common/portable.h"
#include "common/math.h"
#include "common/rng.h"
#include "common/sampling.h"

/* mode 0: sample_cosine_hemisphere (+ pdf_cosine_hemisphere_w), 1: sample_uniform_sphere
 * (+ pdf_uniform_sphere_w), 2: sample_disk_concentric (pdf 1/pi), 3: sample_triangle_bary
 * (pdf 2 on the barycentric triangle). out: x, y, z, pdf per sample. */
__kernel void sampling_test_warp(MLT_KARGS_sampling_test_warp)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    float2 uu = vload2(gid, u);
    float4 r = (float4)(0.0f);
    if (mode == 0u) {
        float3 v = sample_cosine_hemisphere(uu);
        r = (float4)(v, pdf_cosine_hemisphere_w(v));
    } else if (mode == 1u) {
        float3 v = sample_uniform_sphere(uu);
        r = (float4)(v, pdf_uniform_sphere_w());
    } else if (mode == 2u) {
        float2 d = sample_disk_concentric(uu);
        r = (float4)(d.x, d.y, 0.0f, MLT_INV_PI);
    } else if (mode == 3u) {
        float2 b = sample_triangle_bary(uu);
        r = (float4)(b.x, b.y, 0.0f, 2.0f);
    }
    vstore4(r, gid, out);
}

__kernel void sampling_test_cdf(MLT_KARGS_sampling_test_cdf)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    out[gid] = sample_cdf(cdf, n_entries, u[gid]);
}

/* q: key, stream, index, dim per item -> rng_float; also rng_pcg4d(q).x and rng_key(q.x, q.y). */
__kernel void sampling_test_rng(MLT_KARGS_sampling_test_rng)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    uint4 v = vload4(gid, q);
    out_f[gid] = rng_float(v.x, v.y, v.z, v.w);
    vstore4(rng_pcg4d(v), gid, out_hash);
    out_key[gid] = rng_key(v.x, v.y);
}
