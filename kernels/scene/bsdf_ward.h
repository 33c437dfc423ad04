/* Ward's anisotropic model (Mitsuba 0.6 `ward`): with H = wi + wo, h = H / |H| and
 * e = exp(-((h.x / au)^2 + (h.y / av)^2) / h.z^2),
 *   f = kd / pi + ks g e,  g = 1 / (4 pi au av sqrt(cos_i cos_o))    (variant 0, "ward")
 *                              1 / (4 pi au av cos_i cos_o)          (1, "ward-duer")
 *                              |H|^2 / (pi au av H.z^4)              (2, "balanced", 0.6's default)
 * (0.6 drops a glossy value ks g e below 1e-10); the glossy lobe is sampled through h
 * (tan phi_h = av / au tan 2 pi u.y, tan^2 theta_h = -log(1 - u.x) / (cos^2 phi_h / au^2 +
 * sin^2 phi_h / av^2)) with density e / (4 pi au av (h.wi) h.z^3), symmetric in wi, wo; the
 * diffuse one cosine-weighted; picked with probabilities spec_weight and 1 - spec_weight.
 * One-sided, reciprocal; au along the shading tangent.
 * Material: c0/tex0 kd, c1/tex1 ks (scaled as 0.6 scales them, mltcl/scene/bsdfs/phong.py),
 * alpha au, alpha_v av, distribution the variant, spec_weight. */
#ifndef MLT_BSDF_WARD_H
#define MLT_BSDF_WARD_H

MLT_INLINE float3 ward_eval(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo,
                            uint mode, float* pdf_fwd, float* pdf_rev)
{
    (void)mode;   /* reciprocal */
    bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f);
    if (wi.z <= 0.0f || wo.z <= 0.0f) return (float3)(0.0f);
    float au = m->alpha, av = m->alpha_v;
    float3 H = wi + wo;
    float hh = mlt_dot(H, H);
    float3 h = H * mlt_rsqrt(hh);
    float ex = h.x / au, ey = h.y / av;
    float e = exp(-(ex * ex + ey * ey) / (h.z * h.z));
    float g;
    if (m->distribution == 0u)      g = 1.0f / (4.0f * MLT_PI * au * av * mlt_sqrt(wi.z * wo.z));
    else if (m->distribution == 1u) g = 1.0f / (4.0f * MLT_PI * au * av * wi.z * wo.z);
    else                            g = hh / (MLT_PI * au * av * H.z * H.z * H.z * H.z);
    float spec = g * e;
    if (!(spec > 1e-10f)) spec = 0.0f;
    float ws = m->spec_weight;
    float ps = ws * e / (4.0f * MLT_PI * au * av * mlt_dot(h, wi) * h.z * h.z * h.z);
    bsdf_set_pdfs(pdf_fwd, pdf_rev, ps + (1.0f - ws) * pdf_cosine_hemisphere_w(wo),
                  ps + (1.0f - ws) * pdf_cosine_hemisphere_w(wi));
    float3 f = tex_or_const(sc, m->tex0, m->c0, uv) * MLT_INV_PI + tex_or_const(sc, m->tex1, m->c1, uv) * spec;
    return f * wo.z;
}

MLT_INLINE BsdfSample ward_sample(const SceneData* sc, __global const Material* m, float2 uv, float3 wi,
                                  float u_lobe, float2 u)
{
    if (wi.z <= 0.0f) return bsdf_sample_none();
    float3 wo;
    if (u_lobe < m->spec_weight) {           /* glossy: through the half vector */
        float au = m->alpha, av = m->alpha_v;
        float t = 2.0f * MLT_PI * u.y;
        float phi = atan2(av * sin(t), au * cos(t));
        float cp = cos(phi), sp = sin(phi);
        float tan2 = -log(1.0f - u.x) / (cp * cp / (au * au) + sp * sp / (av * av));
        float cz = mlt_rsqrt(1.0f + tan2), sz = mlt_sqrt(mlt_fmax(1.0f - cz * cz, 0.0f));
        float3 h = (float3)(sz * cp, sz * sp, cz);
        wo = h * (2.0f * mlt_dot(wi, h)) - wi;
    } else {
        wo = sample_cosine_hemisphere(u);
    }
    float pdf;     /* 0 below the surface */
    float3 fc = ward_eval(sc, m, uv, wi, wo, MLT_TRANSPORT_RADIANCE, &pdf, 0);
    return lobes_sample_of(wo, fc, pdf);     /* scene/bsdf_phong.h */
}

#endif
