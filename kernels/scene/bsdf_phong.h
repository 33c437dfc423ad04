/* Modified Phong (Mitsuba 0.6 `phong`): with R = (-wi.x, -wi.y, wi.z) the mirror direction
 * and c = max(wo.R, 0),
 *   f = kd / pi + ks (n + 2) / (2 pi) c^n,
 * the glossy lobe sampled with density (n + 1) / (2 pi) c^n (symmetric in wi, wo), the
 * diffuse one cosine-weighted, picked with probabilities spec_weight and 1 - spec_weight.
 * One-sided, reciprocal.
 * Material: c0/tex0 kd, c1/tex1 ks (both scaled as 0.6 scales them, mltcl/scene/bsdfs/phong.py),
 * alpha the exponent n or tex_alpha (the mean of its RGB), spec_weight. */
#ifndef MLT_BSDF_PHONG_H
#define MLT_BSDF_PHONG_H

MLT_INLINE float phong_exponent(const SceneData* sc, __global const Material* m, float2 uv)
{
    if (m->tex_alpha == NULL_INDEX) return m->alpha;
    float3 t = tex_eval(sc, m->tex_alpha, uv);
    return (t.x + t.y + t.z) * (1.0f / 3.0f);
}

/* The sample of direction wo with f cos = fc and density pdf (none where pdf is 0: wo below
 * the surface or off every lobe); also ward's and coating's (included after: codes 10, 12). */
MLT_INLINE BsdfSample lobes_sample_of(float3 wo, float3 fc, float pdf)
{
    BsdfSample bs = bsdf_sample_none();
    if (!(pdf > 0.0f)) return bs;
    bs.wo = wo;
    bs.pdf_w = pdf;
    bs.weight = fc / pdf;
    return bs;
}

/* c^n of the glossy lobe (0 where wo is more than 90 degrees from the mirror of wi) */
MLT_INLINE float phong_lobe(float n, float3 wi, float3 wo)
{
    float c = wo.z * wi.z - wo.x * wi.x - wo.y * wi.y;
    return (c > 0.0f) ? pow(c, n) : 0.0f;
}

MLT_INLINE float3 phong_eval(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo,
                             uint mode, float* pdf_fwd, float* pdf_rev)
{
    (void)mode;   /* reciprocal */
    if (wi.z <= 0.0f || wo.z <= 0.0f) { bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f); return (float3)(0.0f); }
    float n = phong_exponent(sc, m, uv);
    float lobe = phong_lobe(n, wi, wo);
    float ws = m->spec_weight;
    float ps = ws * (n + 1.0f) * MLT_INV_2PI * lobe;
    bsdf_set_pdfs(pdf_fwd, pdf_rev, ps + (1.0f - ws) * pdf_cosine_hemisphere_w(wo),
                  ps + (1.0f - ws) * pdf_cosine_hemisphere_w(wi));
    float3 f = tex_or_const(sc, m->tex0, m->c0, uv) * MLT_INV_PI
             + tex_or_const(sc, m->tex1, m->c1, uv) * ((n + 2.0f) * MLT_INV_2PI * lobe);
    return f * wo.z;
}

MLT_INLINE BsdfSample phong_sample(const SceneData* sc, __global const Material* m, float2 uv, float3 wi,
                                   float u_lobe, float2 u)
{
    if (wi.z <= 0.0f) return bsdf_sample_none();
    float3 wo;
    if (u_lobe < m->spec_weight) {           /* glossy: cos^n around the mirror direction */
        float n = phong_exponent(sc, m, uv);
        float c = pow(u.y, 1.0f / (n + 1.0f));
        float s = mlt_sqrt(mlt_fmax(1.0f - c * c, 0.0f));
        float phi = 2.0f * MLT_PI * u.x;
        Frame fr = frame_from_normal((float3)(-wi.x, -wi.y, wi.z));
        wo = frame_to_world(&fr, (float3)(s * cos(phi), s * sin(phi), c));
    } else {
        wo = sample_cosine_hemisphere(u);
    }
    float pdf;
    float3 fc = phong_eval(sc, m, uv, wi, wo, MLT_TRANSPORT_RADIANCE, &pdf, 0);
    return lobes_sample_of(wo, fc, pdf);
}

#endif
