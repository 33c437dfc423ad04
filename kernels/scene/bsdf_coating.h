/* Smooth dielectric coating (Mitsuba 0.6 `coating`) over a nested BSDF (Material sub0),
 * 0.6's approximate layered model: with eta = ior (int/ext), w' = the refraction of w into
 * the layer (w'.xy = w.xy / eta, the same hemisphere), F(c) the dielectric Fresnel
 * reflectance seen from outside and tau = thickness x sigmaA,
 *   specular: a delta reflection with coefficient ks F(cos_i);
 *   nested:   f cos_o = f_n(wi', wo') cos_o' (1 - F_i)(1 - F_o) exp(-tau (1/cos_i' + 1/cos_o'))
 *                       x cos_o / (eta^2 cos_o')   (solid-angle compression),
 *             density pdf_n(wi', wo') cos_o / (eta^2 cos_o') (1 - P_s).
 * The specular lobe is picked with P_s = F_i s / (F_i s + (1 - F_i)(1 - s)), s = spec_weight
 * = 1 / (1 + mean exp(-2 tau)); the nested lobe samples the nested BSDF at wi' and refracts
 * its direction out. Symmetric in wi, wo (reciprocal, both transport modes alike) when the
 * nested BSDF is. One-sided; the nested BSDF has no delta lobe (mltcl/scene/bsdfs/coating.py).
 * Material: ior, c1/tex1 specular_reflectance, c2/tex2 tau, spec_weight, sub0. */
#ifndef MLT_BSDF_COATING_H
#define MLT_BSDF_COATING_H

/* w refracted into the layer (upper hemisphere kept); its Fresnel reflectance in *F */
MLT_INLINE float3 coating_refract_in(float3 w, float eta, float* F)
{
    float ct, eit, eti;
    *F = fresnel_dielectric(w.z, eta, &ct, &eit, &eti);
    return (float3)(w.x / eta, w.y / eta, -ct);
}

MLT_INLINE float coating_prob_specular(float F, float s)
{
    float ps = F * s, pn = (1.0f - F) * (1.0f - s);
    return ps + pn > 0.0f ? ps / (ps + pn) : 1.0f;
}

MLT_INLINE float3 coating_eval(const SceneData* sc, __global const Material* m, float2 uv,
                               float3 wi, float3 wo, uint mode, float* pdf_fwd, float* pdf_rev)
{
    bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f);
    if (wi.z <= 0.0f || wo.z <= 0.0f) return (float3)(0.0f);
    float eta = m->ior, fi, fo;
    float3 wip = coating_refract_in(wi, eta, &fi), wop = coating_refract_in(wo, eta, &fo);
    if (!(wip.z > 0.0f) || !(wop.z > 0.0f) || fi >= 1.0f || fo >= 1.0f) return (float3)(0.0f);
    float pn_f, pn_r = 0.0f;
    float3 fn = bsdf_eval_leaf(sc, &sc->materials[m->sub0], uv, wip, wop, mode, &pn_f, pdf_rev ? &pn_r : 0);
    float ci = wo.z / (eta * eta * wop.z), cr = wi.z / (eta * eta * wip.z);   /* compression, each way */
    float s = m->spec_weight;
    bsdf_set_pdfs(pdf_fwd, pdf_rev, pn_f * ci * (1.0f - coating_prob_specular(fi, s)),
                  pn_r * cr * (1.0f - coating_prob_specular(fo, s)));
    float3 tau = tex_or_const(sc, m->tex2, m->c2, uv);
    float3 att = exp(-tau * (1.0f / wip.z + 1.0f / wop.z));
    return fn * att * ((1.0f - fi) * (1.0f - fo) * ci);
}

MLT_INLINE BsdfSample coating_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                     float3 wi, float u_lobe, float2 u)
{
    BsdfSample bs = bsdf_sample_none();
    if (wi.z <= 0.0f) return bs;
    float eta = m->ior, fi;
    float3 wip = coating_refract_in(wi, eta, &fi);
    float ps = coating_prob_specular(fi, m->spec_weight);
    if (u_lobe < ps) {                    /* the coat's mirror reflection */
        bs = lobes_sample_of((float3)(-wi.x, -wi.y, wi.z), tex_or_const(sc, m->tex1, m->c1, uv) * fi, ps);
        bs.delta = 1;
        return bs;
    }
    if (fi >= 1.0f || !(wip.z > 0.0f)) return bs;
    float ul = mlt_fmin((u_lobe - ps) / (1.0f - ps), 0x1.fffffep-1f);
    BsdfSample bn = bsdf_sample_leaf(sc, &sc->materials[m->sub0], uv, wip, ul, u);
    if (!(bn.pdf_w > 0.0f) || bn.delta || bn.wo.z <= 0.0f) return bs;
    /* out of the layer: wo.xy = eta wo'.xy */
    float3 wo = (float3)(bn.wo.x * eta, bn.wo.y * eta, 0.0f);
    float st2 = wo.x * wo.x + wo.y * wo.y;
    if (st2 >= 1.0f) return bs;                          /* total internal reflection */
    wo.z = mlt_sqrt(1.0f - st2);
    float pdf;
    float3 fc = coating_eval(sc, m, uv, wi, wo, MLT_TRANSPORT_RADIANCE, &pdf, 0);
    return lobes_sample_of(wo, fc, pdf);     /* scene/bsdf_phong.h (a leaf's, included before) */
}

#endif
