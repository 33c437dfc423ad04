/* Thin dielectric sheet (Mitsuba 3 `thindielectric`): a pane of glass of negligible
 * thickness. Light is reflected with the probability R of the sheet, the Fresnel term F of
 * one interface summed over the internal bounces, R = F + (1 - F)^2 F / (1 - F^2), and
 * otherwise passes straight through (wo = -wi, no change of IOR: eta = 1, and radiance and
 * importance are the same). Both faces alike. A delta BSDF: no eval.
 * Material: ior = int/ext, c1/tex1 specular_reflectance, c2 specular_transmittance. */
#ifndef MLT_BSDF_THINDIELECTRIC_H
#define MLT_BSDF_THINDIELECTRIC_H

MLT_INLINE BsdfSample thindielectric_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                            float3 wi, float u_lobe, float2 u)
{
    (void)u;
    BsdfSample bs = bsdf_sample_none();
    float cos_t, eta_it, eta_ti;
    float r = fresnel_dielectric(mlt_fabs(wi.z), m->ior, &cos_t, &eta_it, &eta_ti);
    if (r < 1.0f) r += (1.0f - r) * (1.0f - r) * r / (1.0f - r * r);
    bs.delta = 1;
    if (u_lobe < r) {
        bs.wo = (float3)(-wi.x, -wi.y, wi.z);
        bs.pdf_w = r;
        bs.weight = tex_or_const(sc, m->tex1, m->c1, uv);
    } else {
        bs.wo = -wi;
        bs.pdf_w = 1.0f - r;
        bs.weight = garr3(m->c2);
    }
    if (!(bs.pdf_w > 0.0f) || wi.z == 0.0f) return bsdf_sample_none();
    return bs;
}

#endif
