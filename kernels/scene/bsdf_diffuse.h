/* Lambertian reflection (Mitsuba `diffuse`): f = R / pi on the front side only. */
#ifndef MLT_BSDF_DIFFUSE_H
#define MLT_BSDF_DIFFUSE_H

MLT_INLINE float3 diffuse_eval(float3 R, float3 wi, float3 wo, float* pdf_w)
{
    if (wi.z <= 0.0f || wo.z <= 0.0f) { *pdf_w = 0.0f; return (float3)(0.0f); }
    *pdf_w = pdf_cosine_hemisphere_w(wo);
    return R * (MLT_INV_PI * wo.z);
}

MLT_INLINE BsdfSample diffuse_sample(float3 R, float3 wi, float2 u)
{
    BsdfSample bs = bsdf_sample_none();
    if (wi.z <= 0.0f) return bs;
    bs.wo = sample_cosine_hemisphere(u);
    bs.pdf_w = pdf_cosine_hemisphere_w(bs.wo);
    if (bs.pdf_w <= 0.0f) return bs;
    bs.weight = R;     /* f cos / pdf = (R/pi) cos / (cos/pi) */
    return bs;
}

#endif
