/* Rough diffuse reflection (Mitsuba 0.6 `roughdiffuse`): Oren-Nayar with the slope-area
 * variance sigma^2 = alpha^2 / 2 (0.6's conversion from a Beckmann-style RMS roughness).
 * With theta_a = max(theta_i, theta_o), theta_b = min, cos dphi = the cosine of the
 * azimuth difference (0 when either direction is within 1e-4 of the normal):
 *   full model (0.6's default): f = rho/pi (C1 + cos dphi C2 tan theta_b
 *        + (1 - |cos dphi|) C3 tan((theta_a + theta_b)/2))
 *        + rho^2/pi C4 (1 - cos dphi (2 theta_b / pi)^2),
 *     C1 = 1 - sigma^2 / (2 (sigma^2 + 0.33)), t = sigma^2 / (sigma^2 + 0.09),
 *     C2 = 0.45 t sin theta_a (cos dphi > 0) or 0.45 t (sin theta_a - (2 theta_b / pi)^3),
 *     C3 = t / 8 (4 theta_a theta_b / pi^2)^2, C4 = 0.17 sigma^2 / (sigma^2 + 0.13);
 *   fast approximation (distribution 1, 0.6's useFastApprox): f = rho/pi (C1 + 0.45 t max(cos dphi, 0)
 *        sin theta_a tan theta_b).
 * Sampled cosine-weighted. One-sided, reciprocal.
 * Material: c0/tex0 reflectance, alpha or tex_alpha (the mean of its RGB, as 0.6 reads it), distribution:
 * 0 the full model, 1 the fast approximation. */
#ifndef MLT_BSDF_ROUGHDIFFUSE_H
#define MLT_BSDF_ROUGHDIFFUSE_H

MLT_INLINE float3 roughdiffuse_f(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo)
{
    float a = m->alpha;
    if (m->tex_alpha != NULL_INDEX) { float3 t = tex_eval(sc, m->tex_alpha, uv); a = (t.x + t.y + t.z) * (1.0f / 3.0f); }
    float s2 = 0.5f * a * a;
    float3 rho = tex_or_const(sc, m->tex0, m->c0, uv);
    float si = mlt_sqrt(mlt_fmax(1.0f - wi.z * wi.z, 0.0f));
    float so = mlt_sqrt(mlt_fmax(1.0f - wo.z * wo.z, 0.0f));
    float cdp = 0.0f;
    if (si > 1e-4f && so > 1e-4f) cdp = clamp((wi.x * wo.x + wi.y * wo.y) / (si * so), -1.0f, 1.0f);
    /* theta_a: the larger zenith angle (the smaller cosine), theta_b the smaller one */
    float sin_a, sin_b, tan_b;
    if (wi.z > wo.z) { sin_a = so; sin_b = si; tan_b = si / wi.z; }
    else             { sin_a = si; sin_b = so; tan_b = so / wo.z; }
    float c1 = 1.0f - 0.5f * s2 / (s2 + 0.33f);
    float t = s2 / (s2 + 0.09f);
    if (m->distribution == 1u)
        return rho * (MLT_INV_PI * (c1 + 0.45f * t * mlt_fmax(cdp, 0.0f) * sin_a * tan_b));
    float th_a = acos(mlt_fmin(mlt_fmin(wi.z, wo.z), 1.0f));
    float th_b = acos(mlt_fmin(mlt_fmax(wi.z, wo.z), 1.0f));
    float k = 2.0f * th_b * MLT_INV_PI;
    float q = 4.0f * MLT_INV_PI * MLT_INV_PI * th_a * th_b;
    float c2 = 0.45f * t * ((cdp > 0.0f) ? sin_a : sin_a - k * k * k);
    float c3 = 0.125f * t * q * q;
    float c4 = 0.17f * s2 / (s2 + 0.13f);
    /* tan((theta_a + theta_b) / 2) = (sin a + sin b) / (cos a + cos b) */
    float tan_half = (sin_a + sin_b) / (mlt_fmin(wi.z, wo.z) + mlt_fmax(wi.z, wo.z));
    float3 single = rho * (c1 + cdp * c2 * tan_b + (1.0f - mlt_fabs(cdp)) * c3 * tan_half);
    float3 twice = rho * rho * (c4 * (1.0f - cdp * k * k));
    return (single + twice) * MLT_INV_PI;
}

MLT_INLINE float3 roughdiffuse_eval(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo,
                                    uint mode, float* pdf_fwd, float* pdf_rev)
{
    (void)mode;   /* reciprocal */
    if (wi.z <= 0.0f || wo.z <= 0.0f) { bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f); return (float3)(0.0f); }
    bsdf_set_pdfs(pdf_fwd, pdf_rev, pdf_cosine_hemisphere_w(wo), pdf_cosine_hemisphere_w(wi));
    return roughdiffuse_f(sc, m, uv, wi, wo) * wo.z;
}

/* diffuse_sample's cosine-weighted direction (scene/bsdf_diffuse.h, included before: code 0),
 * reweighted by f cos / pdf = f pi. */
MLT_INLINE BsdfSample roughdiffuse_sample(const SceneData* sc, __global const Material* m, float2 uv, float3 wi,
                                          float u_lobe, float2 u)
{
    BsdfSample bs = diffuse_sample(sc, m, uv, wi, u_lobe, u);
    if (bs.pdf_w > 0.0f) bs.weight = roughdiffuse_f(sc, m, uv, wi, bs.wo) * MLT_PI;
    return bs;
}

#endif
