/* Smooth plastic (Mitsuba 3 `plastic`): a specular delta reflection with dielectric Fresnel
 * R(eta = ior) over a diffuse substrate with internal scattering:
 *   f_d cos_o = (1 - F_i)(1 - F_o) / eta^2 * rho / (1 - (nonlinear ? rho fdr_int : fdr_int)) cos_o / pi
 * Lobe choice: P_s ~ F_i spec_weight, P_d ~ (1 - F_i)(1 - spec_weight), normalised.
 * eval gives the diffuse part with pdf_w = P_d cos_o / pi; sample returns the specular lobe
 * as delta = 1 with pdf_w = P_s. One-sided, reciprocal.
 * Material: c0/tex0 diffuse_reflectance, c1/tex1 specular_reflectance, ior = int/ext,
 * spec_weight, fdr_int, flags & MLT_MAT_NONLINEAR. */
#ifndef MLT_BSDF_PLASTIC_H
#define MLT_BSDF_PLASTIC_H

MLT_INLINE float plastic_fresnel(float c, float eta)
{
    float ct, eit, eti;
    return fresnel_dielectric(c, eta, &ct, &eit, &eti);
}

/* probability of choosing the diffuse lobe given F_i */
MLT_INLINE float plastic_prob_diffuse(float fi, float spec_weight)
{
    float ps = fi * spec_weight, pd = (1.0f - fi) * (1.0f - spec_weight);
    float s = ps + pd;
    return s > 0.0f ? pd / s : 0.0f;
}

MLT_INLINE float3 plastic_diffuse(const SceneData* sc, __global const Material* m, float2 uv,
                                  float fi, float fo)
{
    float3 rho = tex_or_const(sc, m->tex0, m->c0, uv);
    float3 denom = (m->flags & MLT_MAT_NONLINEAR) ? (float3)(1.0f) - rho * m->fdr_int
                                                  : (float3)(1.0f - m->fdr_int);
    return rho / denom * ((1.0f - fi) * (1.0f - fo) / (m->ior * m->ior));
}

MLT_INLINE float3 plastic_eval(const SceneData* sc, __global const Material* m, float2 uv,
                               float3 wi, float3 wo, uint mode, float* pdf_fwd, float* pdf_rev)
{
    (void)mode;   /* reciprocal */
    bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f);
    if (wi.z <= 0.0f || wo.z <= 0.0f) return (float3)(0.0f);
    float fi = plastic_fresnel(wi.z, m->ior), fo = plastic_fresnel(wo.z, m->ior);
    float pd = plastic_prob_diffuse(fi, m->spec_weight);
    *pdf_fwd = pd * wo.z * MLT_INV_PI;
    if (pdf_rev) *pdf_rev = plastic_prob_diffuse(fo, m->spec_weight) * wi.z * MLT_INV_PI;
    return plastic_diffuse(sc, m, uv, fi, fo) * (wo.z * MLT_INV_PI);
}

MLT_INLINE BsdfSample plastic_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                     float3 wi, float u_lobe, float2 u)
{
    BsdfSample bs = bsdf_sample_none();
    if (wi.z <= 0.0f) return bs;
    float fi = plastic_fresnel(wi.z, m->ior);
    float pd = plastic_prob_diffuse(fi, m->spec_weight);
    float ps = 1.0f - pd;
    if (u_lobe < ps) {
        bs.wo = (float3)(-wi.x, -wi.y, wi.z);
        bs.pdf_w = ps;
        bs.delta = 1;
        bs.weight = tex_or_const(sc, m->tex1, m->c1, uv) * (fi / ps);
        return bs;
    }
    float3 wo = sample_cosine_hemisphere(u);
    if (wo.z <= 0.0f || pd <= 0.0f) return bs;
    float fo = plastic_fresnel(wo.z, m->ior);
    bs.wo = wo;
    bs.pdf_w = pd * wo.z * MLT_INV_PI;
    bs.weight = plastic_diffuse(sc, m, uv, fi, fo) * (1.0f / pd);
    bs.delta = 0;
    return bs;
}

#endif
