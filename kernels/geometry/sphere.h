#ifndef MLT_SPHERE_H
#define MLT_SPHERE_H

MLT_INLINE float3 sphere_center(__global const Sphere* s, float time)
{
    float3 c = garr3(s->center);
    if (s->flags & MLT_PRIM_MOVING) c = mix(c, garr3(s->center1), time);
    return c;
}

/* Nearest root in (tmin, tmax), computed relative to the centre for precision; -1 if none. */
MLT_INLINE float sphere_intersect(float3 o, float3 d, float3 c, float r, float tmin, float tmax)
{
    float3 oc = o - c;
    float a = mlt_dot(d, d);
    float b = mlt_dot(oc, d);
    /* discriminant via the distance of the centre to the line (Haines et al., Ray Tracing Gems ch. 7) */
    float3 l = oc - (b / a) * d;
    float disc = r * r - mlt_dot(l, l);
    if (disc < 0.0f) return -1.0f;
    float sq = mlt_sqrt(a * disc);
    float q = -b - mlt_copysign(sq, b);
    float cc = mlt_dot(oc, oc) - r * r;
    float t0 = cc / q, t1 = q / a;
    if (q == 0.0f) { t0 = 0.0f; t1 = 0.0f; }
    float tn = mlt_fmin(t0, t1), tf = mlt_fmax(t0, t1);
    if (tn > tmin && tn < tmax) return tn;
    if (tf > tmin && tf < tmax) return tf;
    return -1.0f;
}

#endif
