/* Lambertian reflection (Mitsuba `diffuse`): f = R / pi on the front side only.
 * Material: c0/tex0 reflectance. */
#ifndef MLT_BSDF_DIFFUSE_H
#define MLT_BSDF_DIFFUSE_H

MLT_INLINE float3 diffuse_eval(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo,
                               uint mode, float* pdf_fwd, float* pdf_rev)
{
    (void)mode;   /* reciprocal */
    if (wi.z <= 0.0f || wo.z <= 0.0f) { bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f); return (float3)(0.0f); }
    bsdf_set_pdfs(pdf_fwd, pdf_rev, pdf_cosine_hemisphere_w(wo), pdf_cosine_hemisphere_w(wi));
    return tex_or_const(sc, m->tex0, m->c0, uv) * (MLT_INV_PI * wo.z);
}

MLT_INLINE BsdfSample diffuse_sample(const SceneData* sc, __global const Material* m, float2 uv, float3 wi,
                                     float u_lobe, float2 u)
{
    (void)u_lobe;
    BsdfSample bs = bsdf_sample_none();
    if (wi.z <= 0.0f) return bs;
    bs.wo = sample_cosine_hemisphere(u);
    bs.pdf_w = pdf_cosine_hemisphere_w(bs.wo);
    if (bs.pdf_w <= 0.0f) return bs;
    bs.weight = tex_or_const(sc, m->tex0, m->c0, uv);     /* f cos / pdf = (R/pi) cos / (cos/pi) */
    return bs;
}

#endif
