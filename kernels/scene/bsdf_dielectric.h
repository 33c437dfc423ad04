/* Smooth dielectric (Mitsuba `dielectric`): reflection with probability F, refraction
 * otherwise; radiance is scaled by eta_ti^2 on refraction (Veach 1997, sec. 5.2).
 * Material: ior = int/ext, c1/tex1 specular_reflectance, c2 specular_transmittance.
 * A delta BSDF: no eval. */
#ifndef MLT_BSDF_DIELECTRIC_H
#define MLT_BSDF_DIELECTRIC_H

MLT_INLINE BsdfSample dielectric_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                        float3 wi, float u_lobe, float2 u)
{
    (void)u;
    BsdfSample bs = bsdf_sample_none();
    float cos_t, eta_it, eta_ti;
    float r = fresnel_dielectric(wi.z, m->ior, &cos_t, &eta_it, &eta_ti);
    bs.delta = 1;
    if (u_lobe < r) {
        bs.wo = (float3)(-wi.x, -wi.y, wi.z);
        bs.pdf_w = r;
        bs.weight = tex_or_const(sc, m->tex1, m->c1, uv);
    } else {
        bs.wo = (float3)(-eta_ti * wi.x, -eta_ti * wi.y, cos_t);
        bs.pdf_w = 1.0f - r;
        bs.weight = garr3(m->c2) * (eta_ti * eta_ti);
        bs.eta = eta_it;
    }
    if (bs.pdf_w <= 0.0f) return bsdf_sample_none();
    return bs;
}

#endif
