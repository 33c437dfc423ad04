/* BSDF dispatch. Directions are in the local shading frame: wi points toward the previous
 * vertex (the viewer side), wo is the sampled or given direction; both unit length.
 * eval returns f(wi, wo) |cos theta_o| and its sampling density pdf_w; sample returns
 * weight = f |cos| / pdf (delta lobes: the discrete probability is in pdf_w).
 *
 * Material fields per type (host side: mltcl/compile.py):
 *   DIFFUSE        c0/tex0 reflectance
 *   DIELECTRIC     ior = int/ext, c1/tex1 specular_reflectance, c2 specular_transmittance
 *   CONDUCTOR      eta, k, c1/tex1 specular_reflectance
 *   ROUGHCONDUCTOR eta, k, c1/tex1, alpha, distribution (MLT_MICROFACET_*)
 *   PLASTIC        c0/tex0 diffuse, c1/tex1 specular, ior, spec_weight, flags & MLT_MAT_NONLINEAR
 * flags & MLT_MAT_TWOSIDED: the same BSDF on both faces (Mitsuba `twosided`). */
#ifndef MLT_BSDF_H
#define MLT_BSDF_H

/* codes MLT_BSDF_* and MLT_MAT_* flags: common/constants.h (mltcl/device/constants.py) */

typedef struct {
    float3 wo;
    float3 weight;
    float pdf_w;
    float eta;      /* relative IOR crossed (1 for reflection) */
    int delta;
} BsdfSample;

MLT_INLINE BsdfSample bsdf_sample_none(void)
{
    BsdfSample bs;
    bs.wo = (float3)(0.0f, 0.0f, 1.0f); bs.weight = (float3)(0.0f); bs.pdf_w = 0.0f; bs.eta = 1.0f; bs.delta = 0;
    return bs;
}

#include "scene/fresnel.h"
#include "scene/bsdf_diffuse.h"
#include "scene/bsdf_dielectric.h"
#include "scene/bsdf_conductor.h"
#include "scene/bsdf_microfacet.h"
#include "scene/bsdf_plastic.h"

/* 1 if every lobe is a delta (no point in next-event estimation). */
MLT_INLINE int bsdf_is_delta(__global const Material* m)
{
    return m->type == MLT_BSDF_DIELECTRIC || m->type == MLT_BSDF_CONDUCTOR;
}

MLT_INLINE float3 bsdf_eval(const SceneData* sc, __global const Material* m, float2 uv,
                            float3 wi, float3 wo, float* pdf_w)
{
    *pdf_w = 0.0f;
    if ((m->flags & MLT_MAT_TWOSIDED) && wi.z < 0.0f) { wi.z = -wi.z; wo.z = -wo.z; }
    switch (m->type) {
    case MLT_BSDF_DIFFUSE:
        return diffuse_eval(tex_or_const(sc, m->tex0, m->c0, uv), wi, wo, pdf_w);
    case MLT_BSDF_ROUGHCONDUCTOR:
        return roughconductor_eval(sc, m, uv, wi, wo, pdf_w);
    case MLT_BSDF_PLASTIC:
        return plastic_eval(sc, m, uv, wi, wo, pdf_w);
    default:
        return (float3)(0.0f);   /* delta lobes: zero for any given direction pair */
    }
}

MLT_INLINE BsdfSample bsdf_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                  float3 wi, float u_lobe, float2 u)
{
    int flip = (m->flags & MLT_MAT_TWOSIDED) && wi.z < 0.0f;
    if (flip) wi.z = -wi.z;
    BsdfSample bs;
    switch (m->type) {
    case MLT_BSDF_DIFFUSE:        bs = diffuse_sample(tex_or_const(sc, m->tex0, m->c0, uv), wi, u); break;
    case MLT_BSDF_DIELECTRIC:     bs = dielectric_sample(sc, m, uv, wi, u_lobe); break;
    case MLT_BSDF_CONDUCTOR:      bs = conductor_sample(sc, m, uv, wi); break;
    case MLT_BSDF_ROUGHCONDUCTOR: bs = roughconductor_sample(sc, m, uv, wi, u); break;
    case MLT_BSDF_PLASTIC:        bs = plastic_sample(sc, m, uv, wi, u_lobe, u); break;
    default:                      bs = bsdf_sample_none(); break;
    }
    if (flip) bs.wo.z = -bs.wo.z;
    return bs;
}

/* ---------------------------------------------------------------- both transport modes
 * For bidirectional methods. A camera subpath carries radiance, a light subpath importance
 * (MLT_TRANSPORT_*). The non-delta lobes here (diffuse, rough conductor, plastic's
 * substrate) are reciprocal, so f is the same in both modes; only refraction differs:
 * radiance is scaled by eta_ti^2 across an interface, importance is not (Veach 1997, sec.
 * 5.2). The shading-normal correction of the adjoint needs the geometric normal and lives
 * with the path vertices (integrators/bdpt.h shading_correction). */

/* f(wi, wo) without the cosine, with the density of sampling wo from wi (pdf_fwd) and of
 * sampling wi from wo (pdf_rev); 0 for delta lobes. */
MLT_INLINE float3 bsdf_eval_bidir(const SceneData* sc, __global const Material* m, float2 uv,
                                  float3 wi, float3 wo, uint mode, float* pdf_fwd, float* pdf_rev)
{
    (void)mode;   /* reciprocal: the same in both modes */
    float3 fc = bsdf_eval(sc, m, uv, wi, wo, pdf_fwd);
    float3 dummy = bsdf_eval(sc, m, uv, wo, wi, pdf_rev);
    (void)dummy;
    return wo.z != 0.0f ? fc / mlt_fabs(wo.z) : (float3)(0.0f);
}

/* bsdf_sample for transport mode `mode`: the importance weight drops radiance's eta^2. */
MLT_INLINE BsdfSample bsdf_sample_mode(const SceneData* sc, __global const Material* m, float2 uv,
                                       float3 wi, float u_lobe, float2 u, uint mode)
{
    BsdfSample bs = bsdf_sample(sc, m, uv, wi, u_lobe, u);
    if (mode == MLT_TRANSPORT_IMPORTANCE) bs.weight *= bs.eta * bs.eta;   /* bs.eta = eta_it = 1 / eta_ti */
    return bs;
}

/* The sample (radiance transport) of the delta lobe that sends wi to wo, or none (pdf_w 0).
 * The lobe is told by the geometry: reflection is every delta BSDF's first lobe
 * (u_lobe = 0), refraction the dielectric's second. */
MLT_INLINE BsdfSample bsdf_delta_lobe(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo)
{
    int reflect = (wi.z > 0.0f) == (wo.z > 0.0f);
    BsdfSample bs = bsdf_sample(sc, m, uv, wi, reflect ? 0.0f : 0x1.fffffep-1f, (float2)(0.5f));
    return bs.delta && bs.pdf_w > 0.0f && mlt_dot(bs.wo, wo) >= 1.0f - 1e-4f ? bs : bsdf_sample_none();
}

/* The discrete probability with which sampling from wi picks a delta lobe that sends it to
 * wo (0 when none does): the density of a delta sample, forward or, with the directions
 * swapped, reverse. */
MLT_INLINE float bsdf_delta_pdf(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo)
{
    return bsdf_delta_lobe(sc, m, uv, wi, wo).pdf_w;
}

#endif
