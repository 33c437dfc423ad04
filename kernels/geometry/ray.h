#ifndef MLT_RAY_H
#define MLT_RAY_H

typedef struct { float3 o, d; float tmin, tmax, time; } Ray;

typedef struct {
    float t;
    uint prim;      /* NULL_INDEX: miss */
    float b1, b2;   /* triangle barycentrics */
} Hit;

/* Offset a ray origin off a surface along the geometric normal, scaled to the magnitude of p
 * (float32 positions carry a relative error of ~1e-7). */
MLT_INLINE float3 ray_offset(float3 p, float3 ng, float3 dir)
{
    float eps = MLT_EPS_RAY * mlt_fmax(1.0f, max3(fabs(p)));
    return p + ng * (mlt_dot(ng, dir) >= 0.0f ? eps : -eps);
}

/* Far end of a shadow ray toward a point at distance dist from p (the origin having been
 * moved by ray_offset): stop short of the target surface by both offsets, so the light's
 * own surface is never reported as an occluder. Infinite lights: MLT_INF. */
MLT_INLINE float shadow_tmax(float3 p, float3 dir, float dist)
{
    if (!(dist < MLT_INF)) return MLT_INF;
    float3 target = p + dir * dist;
    float eps = MLT_EPS_RAY * (mlt_fmax(1.0f, max3(fabs(p))) + mlt_fmax(1.0f, max3(fabs(target))));
    return dist - 2.0f * eps;
}

#endif
