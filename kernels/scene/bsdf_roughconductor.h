/* Rough conductor (Mitsuba 3 `roughconductor`), Beckmann or GGX microfacets (microfacet.h):
 *   f cos_o = F_conductor(wi.m) D(m) G1(wi, m) G1(wo, m) / (4 cos_i),  m = normalize(wi + wo)
 * pdf_w = pdf_m(wi, m) / (4 wo.m). One-sided, reciprocal.
 * Material: eta, k, c1/tex1 specular_reflectance, alpha/alpha_v/tex_alpha (microfacet_alpha),
 * distribution (MLT_MICROFACET_*). */
#ifndef MLT_BSDF_ROUGHCONDUCTOR_H
#define MLT_BSDF_ROUGHCONDUCTOR_H

MLT_INLINE float3 roughconductor_eval(const SceneData* sc, __global const Material* m, float2 uv,
                                      float3 wi, float3 wo, uint mode, float* pdf_fwd, float* pdf_rev)
{
    (void)mode;   /* reciprocal */
    bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f);
    if (wi.z <= 0.0f || wo.z <= 0.0f) return (float3)(0.0f);
    float3 h = mlt_normalize(wi + wo);
    uint type = m->distribution;
    float2 alpha = microfacet_alpha(sc, m, uv);
    float d = microfacet_D(type, alpha, h);
    if (d == 0.0f) return (float3)(0.0f);
    float wih = mlt_dot(wi, h), woh = mlt_dot(wo, h);
    if (pdf_rev && wih > 0.0f) *pdf_rev = microfacet_pdf_m(type, alpha, wo, h) / (4.0f * wih);
    float g = microfacet_G1(type, alpha, wi, h) * microfacet_G1(type, alpha, wo, h);
    if (woh <= 0.0f) return (float3)(0.0f);
    *pdf_fwd = microfacet_pdf_m(type, alpha, wi, h) / (4.0f * woh);
    float3 F = fresnel_conductor(wih, m->eta, m->k) * tex_or_const(sc, m->tex1, m->c1, uv);
    return F * (d * g / (4.0f * wi.z));
}

MLT_INLINE BsdfSample roughconductor_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                            float3 wi, float u_lobe, float2 u)
{
    (void)u_lobe;
    BsdfSample bs = bsdf_sample_none();
    if (wi.z <= 0.0f) return bs;
    uint type = m->distribution;
    float2 alpha = microfacet_alpha(sc, m, uv);
    float3 h = microfacet_sample(type, alpha, wi, u);
    float wih = mlt_dot(wi, h);
    if (wih <= 0.0f) return bs;
    float3 wo = 2.0f * wih * h - wi;
    if (wo.z <= 0.0f) return bs;
    wo = mlt_normalize(wo);
    float pdf_m = microfacet_pdf_m(type, alpha, wi, h);
    if (!(pdf_m > 0.0f)) return bs;
    float pdf = pdf_m / (4.0f * wih);
    float g1o = microfacet_G1(type, alpha, wo, h);
    float3 F = fresnel_conductor(wih, m->eta, m->k) * tex_or_const(sc, m->tex1, m->c1, uv);
    /* f cos_o / pdf = F D G1i G1o / (4 cos_i) * 4 wo.h / pdf_m; wo.h == wi.h */
    float w;
    if (type == MLT_MICROFACET_GGX) w = g1o;   /* the D G1i wi.h / cos_i factors cancel */
    else w = microfacet_G1(type, alpha, wi, h) * g1o * wih / (wi.z * h.z);
    bs.wo = wo;
    bs.pdf_w = pdf;
    bs.weight = F * w;
    bs.delta = 0;
    bs.eta = 1.0f;
    return bs;
}

#endif
