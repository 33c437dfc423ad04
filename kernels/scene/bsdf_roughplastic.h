/* Rough plastic (Mitsuba 3 `roughplastic`): a diffuse base under a rough dielectric coating
 * (Beckmann or GGX, isotropic):
 *   f cos_o = S F(wi.m) D G / (4 cos_i)                                  (coating, m = normalize(wi + wo))
 *           + rho / (1 - (nonlinear ? rho R_int : R_int)) / eta^2 T(cos_i) T(cos_o) cos_o / pi   (base)
 * T(mu) = the coating's directional transmittance at mu: a 64-entry table over mu in [0, 1]
 * interpolated linearly, and R_int its internal counterpart, both made on the host as Mitsuba
 * makes them (mltcl/scene/bsdfs/roughplastic.py). Lobe choice: P_s ~ (1 - T(cos_i)) spec_weight,
 * P_d ~ T(cos_i) (1 - spec_weight), normalised; the sample weight is the whole f cos over the
 * whole density. One-sided, reciprocal.
 * Material: c0/tex0 diffuse_reflectance, c1/tex1 specular_reflectance, ior = int/ext,
 * spec_weight, fdr_int = R_int, tex2 = the table's first float in the texel pool (a value
 * every 3 floats), alpha, distribution, flags & MLT_MAT_NONLINEAR. */
#ifndef MLT_BSDF_ROUGHPLASTIC_H
#define MLT_BSDF_ROUGHPLASTIC_H

#define ROUGHPLASTIC_TABLE 64

MLT_INLINE float roughplastic_T(const SceneData* sc, __global const Material* m, float mu)
{
    float x = (mu > 0.0f ? mlt_fmin(mu, 1.0f) : 0.0f) * (float)(ROUGHPLASTIC_TABLE - 1);
    int i = min((int)x, ROUGHPLASTIC_TABLE - 2);
    float w = x - (float)i;
    __global const float* t = sc->texels + m->tex2;
    return (1.0f - w) * t[3 * i] + w * t[3 * (i + 1)];
}

MLT_INLINE float roughplastic_p_spec(float t_i, float spec_weight)
{
    float ps = (1.0f - t_i) * spec_weight, pd = t_i * (1.0f - spec_weight);
    return ps + pd > 0.0f ? ps / (ps + pd) : 0.0f;
}

/* density of sampling wo from wi (h = normalize(wi + wo), t_i = T(cos_i)) */
MLT_INLINE float roughplastic_pdf(uint type, float2 a, float3 wi, float3 wo, float3 h, float t_i, float spec_weight)
{
    float ps = roughplastic_p_spec(t_i, spec_weight);
    float woh = mlt_dot(wo, h);
    float spec = woh > 0.0f ? microfacet_pdf_m(type, a, wi, h) / (4.0f * woh) : 0.0f;
    return ps * spec + (1.0f - ps) * pdf_cosine_hemisphere_w(wo);
}

MLT_INLINE float3 roughplastic_eval(const SceneData* sc, __global const Material* m, float2 uv,
                                    float3 wi, float3 wo, uint mode, float* pdf_fwd, float* pdf_rev)
{
    (void)mode;   /* reciprocal */
    bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f);
    if (!(wi.z > 0.0f) || !(wo.z > 0.0f)) return (float3)(0.0f);
    uint type = m->distribution;
    float2 a = (float2)(m->alpha, m->alpha);
    float3 h = mlt_normalize(wi + wo);
    float t_i = roughplastic_T(sc, m, wi.z), t_o = roughplastic_T(sc, m, wo.z);
    *pdf_fwd = roughplastic_pdf(type, a, wi, wo, h, t_i, m->spec_weight);
    if (pdf_rev) *pdf_rev = roughplastic_pdf(type, a, wo, wi, h, t_o, m->spec_weight);
    float ct, eit, eti;
    float F = fresnel_dielectric(mlt_dot(wi, h), m->ior, &ct, &eit, &eti);
    float G = microfacet_G1(type, a, wi, h) * microfacet_G1(type, a, wo, h);
    float3 spec = tex_or_const(sc, m->tex1, m->c1, uv) * (F * microfacet_D(type, a, h) * G / (4.0f * wi.z));
    float3 rho = tex_or_const(sc, m->tex0, m->c0, uv);
    float3 denom = (m->flags & MLT_MAT_NONLINEAR) ? (float3)(1.0f) - rho * m->fdr_int : (float3)(1.0f - m->fdr_int);
    return spec + rho / denom * (MLT_INV_PI * wo.z * t_i * t_o / (m->ior * m->ior));
}

MLT_INLINE BsdfSample roughplastic_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                          float3 wi, float u_lobe, float2 u)
{
    BsdfSample bs = bsdf_sample_none();
    if (!(wi.z > 0.0f)) return bs;
    float t_i = roughplastic_T(sc, m, wi.z);
    float3 wo;
    if (u_lobe < roughplastic_p_spec(t_i, m->spec_weight)) {
        float3 h = microfacet_sample(m->distribution, (float2)(m->alpha, m->alpha), wi, u);
        wo = 2.0f * mlt_dot(wi, h) * h - wi;
        if (wo.z <= 0.0f) return bs;
        wo = mlt_normalize(wo);
    } else {
        wo = sample_cosine_hemisphere(u);
        if (wo.z <= 0.0f) return bs;
    }
    float pdf;
    float3 fc = roughplastic_eval(sc, m, uv, wi, wo, MLT_TRANSPORT_RADIANCE, &pdf, 0);
    if (!(pdf > 0.0f)) return bs;
    bs.wo = wo;
    bs.pdf_w = pdf;
    bs.weight = fc / pdf;
    return bs;
}

#endif
