/* Smooth conductor (Mitsuba `conductor`): mirror reflection times the complex Fresnel term.
 * material="none" is eta = 0, k = 1, for which the Fresnel term is exactly 1.
 * Material: eta, k, c1/tex1 specular_reflectance. A delta BSDF: no eval. */
#ifndef MLT_BSDF_CONDUCTOR_H
#define MLT_BSDF_CONDUCTOR_H

MLT_INLINE BsdfSample conductor_sample(const SceneData* sc, __global const Material* m, float2 uv, float3 wi,
                                       float u_lobe, float2 u)
{
    (void)u_lobe; (void)u;
    BsdfSample bs = bsdf_sample_none();
    if (wi.z <= 0.0f) return bs;
    bs.wo = (float3)(-wi.x, -wi.y, wi.z);
    bs.pdf_w = 1.0f;
    bs.delta = 1;
    bs.weight = fresnel_conductor(wi.z, m->eta, m->k) * tex_or_const(sc, m->tex1, m->c1, uv);
    return bs;
}

#endif
