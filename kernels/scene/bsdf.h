/* The BSDF interface every integrator uses. Directions are in the local shading frame: wi
 * points toward the previous vertex (the viewer side for radiance transport), wo is the
 * sampled or given direction; both unit length.
 *
 *   bsdf_eval_bidir   f(wi, wo) |cos theta_o| in transport mode `mode` (MLT_TRANSPORT_*), with
 *                     the density of sampling wo from wi (pdf_fwd) and of wi from wo (pdf_rev,
 *                     may be 0 when not wanted); 0 for delta lobes
 *   bsdf_eval         the same in radiance mode with the forward density only
 *   bsdf_sample_mode  a direction wo from wi: weight = f |cos| / pdf in mode `mode` (delta
 *                     lobes: the discrete probability is in pdf_w, delta = 1)
 *   bsdf_delta_eval   the delta lobe that maps wi to wo, with both its discrete densities
 *   bsdf_is_delta     every lobe a delta (no next-event estimation, no connection)
 *
 * Each BSDF is one header scene/bsdf_<name>.h defining <name>_sample and (if it has
 * non-delta lobes) <name>_eval with the signatures of bsdf_sample_dispatch and
 * bsdf_eval_dispatch, and one declaration in mltcl/scene/bsdfs/<name>.py (type code, what
 * it reads from a Material, the XML builder). scene/bsdf_dispatch.h, generated from those
 * declarations when a program is assembled, defines the codes MLT_BSDF_*, the mask
 * MLT_BSDF_ALL_DELTA, includes every BSDF header and switches on Material.type.
 * flags & MLT_MAT_TWOSIDED: the same BSDF on both faces (Mitsuba `twosided`). */
#ifndef MLT_BSDF_H
#define MLT_BSDF_H

/* MLT_MAT_* flags and MLT_MICROFACET_*: common/constants.h (mltcl/device/constants.py) */

typedef struct {
    float3 wo;
    float3 weight;
    float pdf_w;
    float eta;      /* relative IOR crossed, eta_it (1 for reflection) */
    int delta;
} BsdfSample;

MLT_INLINE BsdfSample bsdf_sample_none(void)
{
    BsdfSample bs;
    bs.wo = (float3)(0.0f, 0.0f, 1.0f); bs.weight = (float3)(0.0f); bs.pdf_w = 0.0f; bs.eta = 1.0f; bs.delta = 0;
    return bs;
}

/* Both densities of an evaluation: the forward one always, the reverse one when asked. */
MLT_INLINE void bsdf_set_pdfs(float* pdf_fwd, float* pdf_rev, float fwd, float rev)
{
    *pdf_fwd = fwd;
    if (pdf_rev) *pdf_rev = rev;
}

#include "scene/fresnel.h"
#include "scene/microfacet.h"
#include "scene/bsdf_dispatch.h"

/* Mitsuba's `mask`, on any type: the opacity a at uv (Material.opacity, or the luminance of
 * tex_opacity). With a < 1 the surface is the BSDF scaled by a plus a pass-through delta
 * lobe wo = -wi of probability and coefficient 1 - a (Mitsuba's null BSDF); a = 0 is
 * Mitsuba's `null`. */
MLT_INLINE float bsdf_opacity(const SceneData* sc, __global const Material* m, float2 uv)
{
    if (m->tex_opacity == NULL_INDEX) return m->opacity;
    return clamp(luminance(tex_eval(sc, m->tex_opacity, uv)), 0.0f, 1.0f);
}

/* 1 if every lobe is a delta (no point in next-event estimation or a connection). */
MLT_INLINE int bsdf_is_delta(__global const Material* m)
{
    return (int)((MLT_BSDF_ALL_DELTA >> m->type) & 1u) || (m->tex_opacity == NULL_INDEX && m->opacity <= 0.0f);
}

MLT_INLINE float3 bsdf_eval_bidir(const SceneData* sc, __global const Material* m, float2 uv,
                                  float3 wi, float3 wo, uint mode, float* pdf_fwd, float* pdf_rev)
{
    if ((m->flags & MLT_MAT_TWOSIDED) && wi.z < 0.0f) { wi.z = -wi.z; wo.z = -wo.z; }
    float3 f = bsdf_eval_dispatch(sc, m, uv, wi, wo, mode, pdf_fwd, pdf_rev);
    float a = bsdf_opacity(sc, m, uv);
    if (a < 1.0f) {
        f *= a;
        *pdf_fwd *= a;
        if (pdf_rev) *pdf_rev *= a;
    }
    return f;
}

MLT_INLINE float3 bsdf_eval(const SceneData* sc, __global const Material* m, float2 uv,
                            float3 wi, float3 wo, float* pdf_w)
{
    return bsdf_eval_bidir(sc, m, uv, wi, wo, MLT_TRANSPORT_RADIANCE, pdf_w, 0);
}

/* A sample in radiance transport. */
MLT_INLINE BsdfSample bsdf_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                  float3 wi, float u_lobe, float2 u)
{
    float a = bsdf_opacity(sc, m, uv);
    if (a < 1.0f) {
        if (!(u_lobe < a)) {                       /* the pass-through lobe */
            BsdfSample bs = bsdf_sample_none();
            bs.wo = -wi; bs.weight = (float3)(1.0f); bs.pdf_w = 1.0f - a; bs.delta = 1;
            return bs;
        }
        u_lobe /= a;
    }
    int flip = (m->flags & MLT_MAT_TWOSIDED) && wi.z < 0.0f;
    if (flip) wi.z = -wi.z;
    BsdfSample bs = bsdf_sample_dispatch(sc, m, uv, wi, u_lobe, u);
    if (flip) bs.wo.z = -bs.wo.z;
    if (a < 1.0f) bs.pdf_w *= a;
    return bs;
}

/* A camera subpath carries radiance, a light subpath importance (MLT_TRANSPORT_*).
 * Radiance is scaled by eta_ti^2 across an interface, importance is not (Veach 1997, sec.
 * 5.2): the importance weight drops the radiance weight's eta^2. The shading-normal
 * correction of the adjoint needs the geometric normal and lives with the path vertices
 * (integrators/bdpt.h shading_correction). */
MLT_INLINE BsdfSample bsdf_sample_mode(const SceneData* sc, __global const Material* m, float2 uv,
                                       float3 wi, float u_lobe, float2 u, uint mode)
{
    BsdfSample bs = bsdf_sample(sc, m, uv, wi, u_lobe, u);
    if (mode == MLT_TRANSPORT_IMPORTANCE) bs.weight *= bs.eta * bs.eta;   /* bs.eta = eta_it = 1 / eta_ti */
    return bs;
}

/* ---------------------------------------------------------------- delta lobes */
/* The sample (radiance transport) of the delta lobe that sends wi to wo, or none (pdf_w 0).
 * The lobe is told by the geometry: reflection is every delta BSDF's first lobe
 * (u_lobe = 0), refraction (transmission) its last. */
MLT_INLINE BsdfSample bsdf_delta_lobe(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo)
{
    int reflect = (wi.z > 0.0f) == (wo.z > 0.0f);
    BsdfSample bs = bsdf_sample(sc, m, uv, wi, reflect ? 0.0f : 0x1.fffffep-1f, (float2)(0.5f));
    if (bs.delta && bs.pdf_w > 0.0f && mlt_dot(bs.wo, wo) >= 1.0f - 1e-4f) return bs;
    float a = bsdf_opacity(sc, m, uv);
    if (reflect || !(a < 1.0f)) return bsdf_sample_none();
    /* a masked BSDF's own transmission lobe lies just below the pass-through's */
    bs = bsdf_sample(sc, m, uv, wi, a * 0x1.fffffep-1f, (float2)(0.5f));
    return bs.delta && bs.pdf_w > 0.0f && mlt_dot(bs.wo, wo) >= 1.0f - 1e-4f ? bs : bsdf_sample_none();
}

/* The discrete probability with which sampling from wi picks a delta lobe that sends it to
 * wo (0 when none does): the density of a delta sample, forward or, with the directions
 * swapped, reverse. */
MLT_INLINE float bsdf_delta_pdf(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo)
{
    return bsdf_delta_lobe(sc, m, uv, wi, wo).pdf_w;
}

/* A delta lobe at wi (toward the camera side) -> wo: the lobe (reflection or refraction)
 * the geometry names, its coefficient fs |cos_o| in radiance transport (the sampler's
 * weight times its probability) and the densities of picking it from wi and from wo; 0 when
 * no delta lobe maps wi to wo.
 * Both densities are in the measure of the camera side's delta, the one the coefficient is
 * in: sampled from wi the lobe's probability; sampled from wo (a light subpath, importance
 * transport) the lobe's probability in the light side's delta, which a refraction from IOR
 * eta_c (wi's side) to eta_l maps to the camera side's by (eta_c / eta_l)^2 = 1 / bs.eta^2 (the
 * radiance weight's eta^2, which importance transport drops: bsdf_sample_mode). Without
 * it a path that crosses an interface an odd number of times on its light side (an emitter
 * inside glass) gets a light-side density 2.25x too high against BDPT's (ior 1.5). */
MLT_INLINE float3 bsdf_delta_eval(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo,
                                  float* p_fwd, float* p_rev)
{
    *p_fwd = *p_rev = 0.0f;
    BsdfSample bs = bsdf_delta_lobe(sc, m, uv, wi, wo);
    if (!(bs.pdf_w > 0.0f)) return (float3)(0.0f);
    *p_fwd = bs.pdf_w;
    *p_rev = bsdf_delta_pdf(sc, m, uv, wo, wi) / (bs.eta * bs.eta);
    return bs.weight * bs.pdf_w;
}

#endif
