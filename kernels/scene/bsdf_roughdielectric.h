/* Rough dielectric (Mitsuba 3 `roughdielectric`): a rough interface between IORs ext and int
 * (ior = int/ext), Beckmann or GGX microfacets (microfacet.h), after Walter et al. 2007.
 * Both sides; eta_i = the IOR ratio seen from wi (ior when wi.z > 0, else 1 / ior).
 *   reflection   m = normalize(wi + wo), f cos_o = R F D G / (4 |cos_i|), pdf = pdf_m F / (4 |wo.m|)
 *   transmission m = normalize(wi + eta_i wo),
 *                f cos_o = T (1 - F) D G |wi.m| |wo.m| / (|cos_i| (wi.m + eta_i wo.m)^2) [radiance]
 *                pdf = pdf_m (1 - F) eta_i^2 |wo.m| / (wi.m + eta_i wo.m)^2 (the Jacobian dm/dwo)
 * with m in the upper hemisphere, F = F(wi.m), G = G1(wi) G1(wo), pdf_m the density of
 * sampling m as seen from wi flipped above the surface, and zero where wi or wo sees the
 * back of m. Importance transport has the transmission value times eta_i^2 (radiance is
 * scaled by 1 / eta_i^2 = eta_ti^2, importance is not: Veach 1997, sec. 5.2).
 * Material: ior, c1/tex1 specular_reflectance, c2 specular_transmittance,
 * alpha/alpha_v/tex_alpha, distribution. */
#ifndef MLT_BSDF_ROUGHDIELECTRIC_H
#define MLT_BSDF_ROUGHDIELECTRIC_H

MLT_INLINE float3 roughdielectric_eval(const SceneData* sc, __global const Material* m, float2 uv,
                                       float3 wi, float3 wo, uint mode, float* pdf_fwd, float* pdf_rev)
{
    bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f);
    float ci = wi.z, co = wo.z;
    if (ci == 0.0f || co == 0.0f) return (float3)(0.0f);
    int reflect = ci * co > 0.0f;
    float eta = m->ior;
    float eta_i = ci > 0.0f ? eta : 1.0f / eta;
    float3 h = mlt_normalize(wi + wo * (reflect ? 1.0f : eta_i));
    if (h.z < 0.0f) h = -h;
    uint type = m->distribution;
    float2 a = microfacet_alpha(sc, m, uv);
    float d = microfacet_D(type, a, h);
    float wih = mlt_dot(wi, h), woh = mlt_dot(wo, h);
    if (d == 0.0f || wih * ci <= 0.0f || woh * co <= 0.0f) return (float3)(0.0f);
    float ct, eit, eti;
    float F = fresnel_dielectric(wih, eta, &ct, &eit, &eti);
    float G = microfacet_G1(type, a, wi, h) * microfacet_G1(type, a, wo, h);
    float3 wi_up = ci > 0.0f ? wi : -wi, wo_up = co > 0.0f ? wo : -wo;
    float pm_i = microfacet_pdf_m(type, a, wi_up, h);
    if (reflect) {
        *pdf_fwd = pm_i * F / (4.0f * mlt_fabs(woh));
        if (pdf_rev) *pdf_rev = microfacet_pdf_m(type, a, wo_up, h) * F / (4.0f * mlt_fabs(wih));
        return tex_or_const(sc, m->tex1, m->c1, uv) * (F * d * G / (4.0f * mlt_fabs(ci)));
    }
    float den = wih + eta_i * woh;
    *pdf_fwd = pm_i * (1.0f - F) * eta_i * eta_i * mlt_fabs(woh) / (den * den);
    if (pdf_rev) {
        float eta_o = 1.0f / eta_i, den_o = woh + eta_o * wih;
        float Fo = fresnel_dielectric(woh, eta, &ct, &eit, &eti);
        *pdf_rev = microfacet_pdf_m(type, a, wo_up, h) * (1.0f - Fo) * eta_o * eta_o * mlt_fabs(wih) / (den_o * den_o);
    }
    float v = (1.0f - F) * d * G * mlt_fabs(wih * woh) / (mlt_fabs(ci) * den * den);
    if (mode == MLT_TRANSPORT_IMPORTANCE) v *= eta_i * eta_i;
    return garr3(m->c2) * v;
}

MLT_INLINE BsdfSample roughdielectric_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                             float3 wi, float u_lobe, float2 u)
{
    BsdfSample bs = bsdf_sample_none();
    float ci = wi.z;
    if (ci == 0.0f) return bs;
    uint type = m->distribution;
    float2 a = microfacet_alpha(sc, m, uv);
    float3 wi_up = ci > 0.0f ? wi : -wi;
    float3 h = microfacet_sample(type, a, wi_up, u);
    float pm = microfacet_pdf_m(type, a, wi_up, h);
    if (!(pm > 0.0f)) return bs;
    float wih = mlt_dot(wi, h);
    if (wih * ci <= 0.0f) return bs;
    float ct, eta_it, eta_ti;
    float F = fresnel_dielectric(wih, m->ior, &ct, &eta_it, &eta_ti);
    float3 wo;
    float3 tint;
    if (u_lobe < F) {
        wo = mlt_normalize(2.0f * wih * h - wi);
        if (wo.z * ci <= 0.0f) return bs;
        bs.pdf_w = pm * F / (4.0f * mlt_fabs(mlt_dot(wo, h)));
        tint = tex_or_const(sc, m->tex1, m->c1, uv);
    } else {
        wo = mlt_normalize(h * (wih * eta_ti + ct) - wi * eta_ti);
        if (wo.z * ci >= 0.0f) return bs;
        float woh = mlt_dot(wo, h);
        float den = wih + eta_it * woh;
        bs.pdf_w = pm * (1.0f - F) * eta_it * eta_it * mlt_fabs(woh) / (den * den);
        tint = garr3(m->c2) * (eta_ti * eta_ti);
        bs.eta = eta_it;
    }
    float g1o = microfacet_G1(type, a, wo, h);
    /* f cos_o / pdf: G1(wo) for GGX's visible normals, G |wi.m| / (|cos_i| cos_m) for Beckmann */
    float w = type == MLT_MICROFACET_GGX ? g1o
            : microfacet_G1(type, a, wi, h) * g1o * mlt_fabs(wih) / (mlt_fabs(ci) * h.z);
    if (!(bs.pdf_w > 0.0f) || !(w > 0.0f)) return bsdf_sample_none();
    bs.wo = wo;
    bs.weight = tint * w;
    return bs;
}

#endif
