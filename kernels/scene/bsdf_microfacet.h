/* Rough conductor (Mitsuba 3 `roughconductor`), isotropic Beckmann or GGX microfacets.
 *   f cos_o = F_conductor(wi.m) D(m) G(wi, wo, m) / (4 cos_i),  m = mlt_normalize(wi + wo)
 * G = G1(wi) G1(wo) (separable Smith); G1 is the exact form for GGX and Walter et al.'s
 * rational approximation for Beckmann (as Mitsuba's MicrofacetDistribution::smith_g1).
 * Sampling: GGX draws visible normals (Heitz 2018, exact for GGX), pdf_w =
 * G1(wi) max(0, wi.m) D(m) / (cos_i 4 wo.m); Beckmann draws D(m) cos_m (exact sampling
 * of the normal distribution), pdf_w = D(m) cos_m / (4 wo.m). Both one-sided. */
#ifndef MLT_BSDF_MICROFACET_H
#define MLT_BSDF_MICROFACET_H

/* MLT_MICROFACET_BECKMANN / _GGX: common/constants.h */

/* Normal distribution D(m), normalised so that int D(m) cos_m dm = 1. */
MLT_INLINE float microfacet_D(uint type, float alpha, float3 m)
{
    float c = m.z;
    if (c <= 0.0f) return 0.0f;
    float c2 = c * c;
    float a2 = alpha * alpha;
    float t2 = (1.0f - c2) / (c2 * a2);   /* tan^2 theta / alpha^2 */
    float r;
    if (type == MLT_MICROFACET_GGX) r = 1.0f / (MLT_PI * a2 * c2 * c2 * sqr(1.0f + t2));
    else r = exp(-t2) / (MLT_PI * a2 * c2 * c2);
    return r > 1e-20f ? r : 0.0f;
}

/* Smith masking G1(v, m), 0 where v is on the back of m or of the macro surface. */
MLT_INLINE float microfacet_G1(uint type, float alpha, float3 v, float3 m)
{
    if (mlt_dot(v, m) * v.z <= 0.0f) return 0.0f;
    float xy2 = alpha * alpha * (v.x * v.x + v.y * v.y);
    if (xy2 <= 0.0f) return 1.0f;
    float ta2 = xy2 / (v.z * v.z);            /* alpha^2 tan^2 theta_v */
    if (type == MLT_MICROFACET_GGX) return 2.0f / (1.0f + mlt_sqrt(1.0f + ta2));
    float a = mlt_rsqrt(ta2);                      /* 1 / (alpha tan theta) */
    if (a >= 1.6f) return 1.0f;
    return (3.535f * a + 2.181f * a * a) / (1.0f + 2.276f * a + 2.577f * a * a);
}

/* Density of the microfacet normal m as sampled by microfacet_sample (per solid angle of m). */
MLT_INLINE float microfacet_pdf_m(uint type, float alpha, float3 wi, float3 m)
{
    float d = microfacet_D(type, alpha, m);
    if (type == MLT_MICROFACET_GGX)
        return d * microfacet_G1(type, alpha, wi, m) * mlt_fmax(mlt_dot(wi, m), 0.0f) / wi.z;
    return d * m.z;
}

MLT_INLINE float3 microfacet_sample(uint type, float alpha, float3 wi, float2 u)
{
    if (type == MLT_MICROFACET_GGX) {
        /* Heitz 2018, "Sampling the GGX Distribution of Visible Normals" */
        float3 vh = mlt_normalize((float3)(alpha * wi.x, alpha * wi.y, wi.z));
        float lensq = vh.x * vh.x + vh.y * vh.y;
        float3 t1 = lensq > 0.0f ? (float3)(-vh.y, vh.x, 0.0f) * mlt_rsqrt(lensq) : (float3)(1.0f, 0.0f, 0.0f);
        float3 t2 = mlt_cross(vh, t1);
        float r = mlt_sqrt(u.x);
        float2 sc = mlt_sincos_2pi(u.y);
        float p1 = r * sc.y, p2 = r * sc.x;
        float s = 0.5f * (1.0f + vh.z);
        p2 = (1.0f - s) * safe_sqrt(1.0f - p1 * p1) + s * p2;
        float3 nh = p1 * t1 + p2 * t2 + safe_sqrt(1.0f - p1 * p1 - p2 * p2) * vh;
        return mlt_normalize((float3)(alpha * nh.x, alpha * nh.y, mlt_fmax(nh.z, 1e-7f)));
    }
    /* Beckmann: tan^2 theta_m = -alpha^2 log(1 - u) gives density D(m) cos_m */
    float t2 = -alpha * alpha * log(1.0f - u.x);
    float cm = mlt_rsqrt(1.0f + t2);
    float sm = safe_sqrt(1.0f - cm * cm);
    float2 sc = mlt_sincos_2pi(u.y);
    return (float3)(sm * sc.y, sm * sc.x, cm);
}

MLT_INLINE float3 roughconductor_eval(const SceneData* sc, __global const Material* m, float2 uv,
                                      float3 wi, float3 wo, float* pdf_w)
{
    *pdf_w = 0.0f;
    if (wi.z <= 0.0f || wo.z <= 0.0f) return (float3)(0.0f);
    float3 h = mlt_normalize(wi + wo);
    uint type = m->distribution;
    float alpha = m->alpha;
    float d = microfacet_D(type, alpha, h);
    if (d == 0.0f) return (float3)(0.0f);
    float g = microfacet_G1(type, alpha, wi, h) * microfacet_G1(type, alpha, wo, h);
    float woh = mlt_dot(wo, h);
    if (woh <= 0.0f) return (float3)(0.0f);
    *pdf_w = microfacet_pdf_m(type, alpha, wi, h) / (4.0f * woh);
    float3 F = fresnel_conductor(mlt_dot(wi, h), m->eta, m->k) * tex_or_const(sc, m->tex1, m->c1, uv);
    return F * (d * g / (4.0f * wi.z));
}

MLT_INLINE BsdfSample roughconductor_sample(const SceneData* sc, __global const Material* m, float2 uv,
                                            float3 wi, float2 u)
{
    BsdfSample bs = bsdf_sample_none();
    if (wi.z <= 0.0f) return bs;
    uint type = m->distribution;
    float alpha = m->alpha;
    float3 h = microfacet_sample(type, alpha, wi, u);
    float wih = mlt_dot(wi, h);
    if (wih <= 0.0f) return bs;
    float3 wo = 2.0f * wih * h - wi;
    if (wo.z <= 0.0f) return bs;
    wo = mlt_normalize(wo);
    float pdf_m = microfacet_pdf_m(type, alpha, wi, h);
    if (!(pdf_m > 0.0f)) return bs;
    float pdf = pdf_m / (4.0f * wih);
    float g1o = microfacet_G1(type, alpha, wo, h);
    float3 F = fresnel_conductor(wih, m->eta, m->k) * tex_or_const(sc, m->tex1, m->c1, uv);
    /* f cos_o / pdf = F D G1i G1o / (4 cos_i) * 4 wo.h / pdf_m; wo.h == wi.h */
    float w;
    if (type == MLT_MICROFACET_GGX) w = g1o;   /* the D G1i wi.h / cos_i factors cancel */
    else w = microfacet_G1(type, alpha, wi, h) * g1o * wih / (wi.z * h.z);
    bs.wo = wo;
    bs.pdf_w = pdf;
    bs.weight = F * w;
    bs.delta = 0;
    bs.eta = 1.0f;
    return bs;
}

#endif
