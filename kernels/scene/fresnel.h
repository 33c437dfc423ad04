#ifndef MLT_FRESNEL_H
#define MLT_FRESNEL_H

/* Unpolarised Fresnel reflectance of a dielectric interface with relative IOR eta =
 * int/ext, following Mitsuba 3's fresnel(): returns R and sets cos_theta_t (signed, the
 * opposite hemisphere of cos_theta_i), eta_it and eta_ti. */
MLT_INLINE float fresnel_dielectric(float cos_theta_i, float eta, float* cos_theta_t, float* eta_it, float* eta_ti)
{
    int outside = cos_theta_i >= 0.0f;
    float rcp_eta = 1.0f / eta;
    *eta_it = outside ? eta : rcp_eta;
    *eta_ti = outside ? rcp_eta : eta;
    float ct_sqr = 1.0f - sqr(*eta_ti) * (1.0f - sqr(cos_theta_i));
    float ci = mlt_fabs(cos_theta_i);
    float ct = safe_sqrt(ct_sqr);
    float r;
    if (eta == 1.0f) r = 0.0f;
    else if (ci == 0.0f) r = 1.0f;
    else {
        float a_s = (-(*eta_it) * ct + ci) / ((*eta_it) * ct + ci);
        float a_p = (-(*eta_it) * ci + ct) / ((*eta_it) * ci + ct);
        r = 0.5f * (a_s * a_s + a_p * a_p);
    }
    *cos_theta_t = cos_theta_i >= 0.0f ? -ct : ct;
    return r;
}

/* Conductor Fresnel with complex IOR eta + i k per channel (Mitsuba 3 fresnel_conductor). */
MLT_INLINE float fresnel_conductor1(float ci, float eta_r, float eta_i)
{
    float c2 = ci * ci, s2 = 1.0f - c2, s4 = s2 * s2;
    float t1 = eta_r * eta_r - eta_i * eta_i - s2;
    float a2pb2 = safe_sqrt(t1 * t1 + 4.0f * eta_i * eta_i * eta_r * eta_r);
    float a = safe_sqrt(0.5f * (a2pb2 + t1));
    float term1 = a2pb2 + c2, term2 = 2.0f * ci * a;
    float r_s = (term1 - term2) / (term1 + term2);
    float term3 = a2pb2 * c2 + s4, term4 = term2 * s2;
    float r_p = r_s * (term3 - term4) / (term3 + term4);
    return 0.5f * (r_s + r_p);
}

MLT_INLINE float3 fresnel_conductor(float ci, __global const float* eta, __global const float* k)
{
    return (float3)(fresnel_conductor1(ci, eta[0], k[0]), fresnel_conductor1(ci, eta[1], k[1]),
                    fresnel_conductor1(ci, eta[2], k[2]));
}

#endif
