/* Microfacet distributions (Mitsuba 3 MicrofacetDistribution), Beckmann or GGX (or 0.6's
 * Ashikhmin-Shirley, below) with
 * roughness a = (alpha_u, alpha_v) along the shading frame's tangents (isotropic: equal).
 * G1 is the exact form for GGX and Walter et al.'s rational approximation for Beckmann (as
 * Mitsuba's smith_g1). Sampling: GGX draws visible normals (Heitz 2018, exact for GGX),
 * density D(m) G1(wi) max(0, wi.m) / cos_i; Beckmann draws D(m) cos_m (exact sampling of
 * the normal distribution). wi above the surface (wi.z > 0) for the densities. */
#ifndef MLT_MICROFACET_H
#define MLT_MICROFACET_H

/* MLT_MICROFACET_BECKMANN / _GGX / _AS: common/constants.h */

/* Mitsuba 0.6's Ashikhmin-Shirley distribution (a roughconductor's "as") takes Phong
 * exponents e = max(2 / alpha^2 - 2, 0) along the two tangents:
 * D(m) = sqrt((e_u + 2)(e_v + 2)) / 2 pi cos_m^(e(m)), e(m) = (e_u m_x^2 + e_v m_y^2) /
 * sin_m^2, sampled exactly with density D(m) cos_m; its G1 is the Beckmann rational
 * approximation at b = sqrt(e(v) / 2 + 1) / tan theta_v, as 0.6's smithG1. */
MLT_INLINE float2 microfacet_as_exponents(float2 a)
{
    return (float2)(mlt_fmax(2.0f / (a.x * a.x) - 2.0f, 0.0f), mlt_fmax(2.0f / (a.y * a.y) - 2.0f, 0.0f));
}

/* The roughness of material m at uv: (alpha, alpha_v), or alpha's texture (red channel) for
 * both (Material.tex_alpha). */
MLT_INLINE float2 microfacet_alpha(const SceneData* sc, __global const Material* m, float2 uv)
{
    if (m->tex_alpha != NULL_INDEX) {
        float a = mlt_fmax(tex_eval(sc, m->tex_alpha, uv).x, 1e-4f);
        return (float2)(a, a);
    }
    return (float2)(m->alpha, m->alpha_v);
}

/* Normal distribution D(m), normalised so that int D(m) cos_m dm = 1. */
MLT_INLINE float microfacet_D(uint type, float2 a, float3 m)
{
    float c = m.z;
    if (c <= 0.0f) return 0.0f;
    float c2 = c * c;
    if (type == MLT_MICROFACET_AS) {
        float2 e = microfacet_as_exponents(a);
        float s2 = m.x * m.x + m.y * m.y;
        float ex = s2 > 0.0f ? (e.x * m.x * m.x + e.y * m.y * m.y) / s2 : 0.5f * (e.x + e.y);
        float r = mlt_sqrt((e.x + 2.0f) * (e.y + 2.0f)) * (0.5f / MLT_PI) * pow(c, ex);
        return r > 1e-20f ? r : 0.0f;
    }
    float axy = a.x * a.y;
    float t2 = (sqr(m.x / a.x) + sqr(m.y / a.y)) / c2;   /* tan^2 theta scaled by the roughness */
    float r;
    if (type == MLT_MICROFACET_GGX) r = 1.0f / (MLT_PI * axy * c2 * c2 * sqr(1.0f + t2));
    else r = exp(-t2) / (MLT_PI * axy * c2 * c2);
    return r > 1e-20f ? r : 0.0f;
}

/* Smith masking G1(v, m), 0 where v is on the back of m or of the macro surface. */
MLT_INLINE float microfacet_G1(uint type, float2 a, float3 v, float3 m)
{
    if (mlt_dot(v, m) * v.z <= 0.0f) return 0.0f;
    if (type == MLT_MICROFACET_AS) {
        float s2 = v.x * v.x + v.y * v.y;
        if (s2 <= 0.0f) return 1.0f;
        float2 e = microfacet_as_exponents(a);
        float ex = (e.x * v.x * v.x + e.y * v.y * v.y) / s2;
        float b = mlt_sqrt(0.5f * ex + 1.0f) * mlt_fabs(v.z) * mlt_rsqrt(s2);   /* / tan theta_v */
        if (b >= 1.6f) return 1.0f;
        return (3.535f * b + 2.181f * b * b) / (1.0f + 2.276f * b + 2.577f * b * b);
    }
    float xy2 = sqr(a.x * v.x) + sqr(a.y * v.y);
    if (xy2 <= 0.0f) return 1.0f;
    float ta2 = xy2 / (v.z * v.z);            /* alpha^2 tan^2 theta_v */
    if (type == MLT_MICROFACET_GGX) return 2.0f / (1.0f + mlt_sqrt(1.0f + ta2));
    float b = mlt_rsqrt(ta2);                 /* 1 / (alpha tan theta) */
    if (b >= 1.6f) return 1.0f;
    return (3.535f * b + 2.181f * b * b) / (1.0f + 2.276f * b + 2.577f * b * b);
}

/* Density of the microfacet normal m as sampled by microfacet_sample (per solid angle of m). */
MLT_INLINE float microfacet_pdf_m(uint type, float2 a, float3 wi, float3 m)
{
    float d = microfacet_D(type, a, m);
    if (type == MLT_MICROFACET_GGX)
        return d * microfacet_G1(type, a, wi, m) * mlt_fmax(mlt_dot(wi, m), 0.0f) / wi.z;
    return d * m.z;
}

MLT_INLINE float3 microfacet_sample(uint type, float2 a, float3 wi, float2 u)
{
    if (type == MLT_MICROFACET_GGX) {
        /* Heitz 2018, "Sampling the GGX Distribution of Visible Normals" */
        float3 vh = mlt_normalize((float3)(a.x * wi.x, a.y * wi.y, wi.z));
        float lensq = vh.x * vh.x + vh.y * vh.y;
        float3 t1 = lensq > 0.0f ? (float3)(-vh.y, vh.x, 0.0f) * mlt_rsqrt(lensq) : (float3)(1.0f, 0.0f, 0.0f);
        float3 t2 = mlt_cross(vh, t1);
        float r = mlt_sqrt(u.x);
        float2 sc = mlt_sincos_2pi(u.y);
        float p1 = r * sc.y, p2 = r * sc.x;
        float s = 0.5f * (1.0f + vh.z);
        p2 = (1.0f - s) * safe_sqrt(1.0f - p1 * p1) + s * p2;
        float3 nh = p1 * t1 + p2 * t2 + safe_sqrt(1.0f - p1 * p1 - p2 * p2) * vh;
        return mlt_normalize((float3)(a.x * nh.x, a.y * nh.y, mlt_fmax(nh.z, 1e-7f)));
    }
    if (type == MLT_MICROFACET_AS) {
        /* the azimuth in a quadrant from tan phi = k tan(pi/2 t), k = sqrt((e_u + 2) / (e_v + 2)),
         * mirrored into the four; then cos_m = (1 - u0)^(1 / (e(phi) + 2)) */
        float2 e = microfacet_as_exponents(a);
        float q = mlt_fmin(floor(4.0f * u.y), 3.0f);
        float t = mlt_fmin(4.0f * u.y - q, 0x1.fffffep-1f);
        int odd = (int)q & 1;
        float phi = atan(mlt_sqrt((e.x + 2.0f) / (e.y + 2.0f)) * tan(0.5f * MLT_PI * (odd ? 1.0f - t : t)));
        phi = q == 0.0f ? phi : q == 1.0f ? MLT_PI - phi : q == 2.0f ? MLT_PI + phi : 2.0f * MLT_PI - phi;
        float cp = cos(phi), sp = sin(phi);
        float ex = e.x * cp * cp + e.y * sp * sp;
        float cm = pow(1.0f - u.x, 1.0f / (ex + 2.0f));
        float sm = safe_sqrt(1.0f - cm * cm);
        return (float3)(sm * cp, sm * sp, cm);
    }
    /* Beckmann: the azimuth from tan phi = (a_v / a_u) tan(2 pi u1), then tan^2 theta_m =
     * -alpha(phi)^2 log(1 - u0), alpha(phi)^-2 = cos^2 phi / a_u^2 + sin^2 phi / a_v^2,
     * gives density D(m) cos_m */
    float2 sc = mlt_sincos_2pi(u.y);
    float2 dir = (float2)(a.x * sc.y, a.y * sc.x);
    dir *= mlt_rsqrt(dir.x * dir.x + dir.y * dir.y);                  /* (cos phi, sin phi) */
    float inv_a2 = sqr(dir.x / a.x) + sqr(dir.y / a.y);
    float t2 = -log(1.0f - u.x) / inv_a2;
    float cm = mlt_rsqrt(1.0f + t2);
    float sm = safe_sqrt(1.0f - cm * cm);
    return (float3)(sm * dir.x, sm * dir.y, cm);
}

#endif
