/* Blend (Mitsuba 3 `blendbsdf`): f = (1 - w) f_0 + w f_1 of the two Materials sub0 and sub1
 * (each with its own twosided flag), w = weight or the luminance of tex_weight; pdf the same
 * mix of their densities. Sampling picks sub0 with probability 1 - w, sub1 otherwise, and
 * weighs by the whole f cos over the whole density. The two have no delta lobe (the builder's
 * restriction, mltcl/scene/bsdfs/blendbsdf.py). */
#ifndef MLT_BSDF_BLENDBSDF_H
#define MLT_BSDF_BLENDBSDF_H

MLT_INLINE float blendbsdf_weight(const SceneData* sc, __global const Material* m, float2 uv)
{
    if (m->tex_weight == NULL_INDEX) return m->weight;
    return clamp(luminance(tex_eval(sc, m->tex_weight, uv)), 0.0f, 1.0f);
}

MLT_INLINE float3 blendbsdf_sub_eval(const SceneData* sc, __global const Material* s, float2 uv, float3 wi, float3 wo,
                                     uint mode, float* pdf_fwd, float* pdf_rev)
{
    if ((s->flags & MLT_MAT_TWOSIDED) && wi.z < 0.0f) { wi.z = -wi.z; wo.z = -wo.z; }
    return bsdf_eval_leaf(sc, s, uv, wi, wo, mode, pdf_fwd, pdf_rev);
}

MLT_INLINE float3 blendbsdf_eval(const SceneData* sc, __global const Material* m, float2 uv,
                                 float3 wi, float3 wo, uint mode, float* pdf_fwd, float* pdf_rev)
{
    float w = blendbsdf_weight(sc, m, uv);
    float p0f, p0r = 0.0f, p1f, p1r = 0.0f;
    float3 f0 = blendbsdf_sub_eval(sc, &sc->materials[m->sub0], uv, wi, wo, mode, &p0f, pdf_rev ? &p0r : 0);
    float3 f1 = blendbsdf_sub_eval(sc, &sc->materials[m->sub1], uv, wi, wo, mode, &p1f, pdf_rev ? &p1r : 0);
    bsdf_set_pdfs(pdf_fwd, pdf_rev, (1.0f - w) * p0f + w * p1f, (1.0f - w) * p0r + w * p1r);
    return (1.0f - w) * f0 + w * f1;
}

MLT_INLINE BsdfSample blendbsdf_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                       float3 wi, float u_lobe, float2 u)
{
    float w = blendbsdf_weight(sc, m, uv);
    int second = u_lobe >= 1.0f - w;
    __global const Material* s = &sc->materials[second ? m->sub1 : m->sub0];
    float ul = second ? (u_lobe - (1.0f - w)) / w : u_lobe / (1.0f - w);
    int flip = (s->flags & MLT_MAT_TWOSIDED) && wi.z < 0.0f;
    float3 wl = wi;
    if (flip) wl.z = -wl.z;
    BsdfSample bs = bsdf_sample_leaf(sc, s, uv, wl, mlt_fmin(ul, 0x1.fffffep-1f), u);
    if (!(bs.pdf_w > 0.0f)) return bsdf_sample_none();
    if (flip) bs.wo.z = -bs.wo.z;
    float pdf;
    float3 fc = blendbsdf_eval(sc, m, uv, wi, bs.wo, MLT_TRANSPORT_RADIANCE, &pdf, 0);
    if (!(pdf > 0.0f)) return bsdf_sample_none();
    bs.pdf_w = pdf;
    bs.weight = fc / pdf;
    return bs;
}

#endif
