/* Warps from [0,1)^2 and their densities. Suffix: _w = per solid angle, _a = per area. */
#ifndef MLT_SAMPLING_H
#define MLT_SAMPLING_H

/* Shirley-Chiu concentric map, as Mitsuba's square_to_uniform_disk_concentric. */
MLT_INLINE float2 sample_disk_concentric(float2 u)
{
    float x = 2.0f * u.x - 1.0f, y = 2.0f * u.y - 1.0f;
    if (x == 0.0f && y == 0.0f) return (float2)(0.0f, 0.0f);
    /* phi = (pi/4) y/x, or pi/2 - (pi/4) x/y: both from sin and cos of an angle in [-pi/4, pi/4] */
    if (mlt_fabs(x) > mlt_fabs(y)) {
        float2 sc = mlt_sincos_quarter((MLT_PI / 4.0f) * (y / x));
        return (float2)(x * sc.y, x * sc.x);
    }
    float2 sc = mlt_sincos_quarter((MLT_PI / 4.0f) * (x / y));
    return (float2)(y * sc.x, y * sc.y);
}

MLT_INLINE float3 sample_cosine_hemisphere(float2 u)
{
    float2 d = sample_disk_concentric(u);
    float z = safe_sqrt(1.0f - d.x * d.x - d.y * d.y);
    return (float3)(d.x, d.y, z);
}
MLT_INLINE float pdf_cosine_hemisphere_w(float3 v) { return v.z > 0.0f ? v.z * MLT_INV_PI : 0.0f; }

MLT_INLINE float3 sample_uniform_sphere(float2 u)
{
    float z = 1.0f - 2.0f * u.y;
    float r = safe_sqrt(1.0f - z * z);
    float2 sc = mlt_sincos_2pi(u.x);
    return (float3)(r * sc.y, r * sc.x, z);
}
MLT_INLINE float pdf_uniform_sphere_w(void) { return MLT_INV_4PI; }

/* Uniform point on a triangle (barycentrics b1, b2), Heitz 2019 low-distortion map is not
 * needed: the classic square-root map is exact. */
MLT_INLINE float2 sample_triangle_bary(float2 u)
{
    float su = mlt_sqrt(u.x);
    return (float2)(1.0f - su, u.y * su);
}

/* Binary search in a CDF with n+1 entries (cdf[0] = 0, cdf[n] = 1): index i with
 * cdf[i] <= u < cdf[i+1], skipping zero-width entries. */
MLT_INLINE uint sample_cdf(__global const float* cdf, uint n, float u)
{
    uint lo = 0u, hi = n;   /* invariant: cdf[lo] <= u, answer in [lo, hi) */
    while (hi - lo > 1u) {
        uint mid = (lo + hi) >> 1;
        if (cdf[mid] <= u) lo = mid; else hi = mid;
    }
    return lo;
}

#endif
