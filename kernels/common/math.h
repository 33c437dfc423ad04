/* Vector helpers. Memory holds plain float[3] (vload3/vstore3); registers use float3. */
#ifndef MLT_MATH_H
#define MLT_MATH_H

MLT_INLINE float3 load3(__global const float* p, uint i) { return vload3(i, p); }
MLT_INLINE float3 arr3(const float* a) { return (float3)(a[0], a[1], a[2]); }
MLT_INLINE float3 garr3(__global const float* a) { return (float3)(a[0], a[1], a[2]); }
MLT_INLINE float3 carr3(__constant const float* a) { return (float3)(a[0], a[1], a[2]); }

MLT_INLINE float luminance(float3 c) { return 0.212671f * c.x + 0.715160f * c.y + 0.072169f * c.z; }
MLT_INLINE float max3(float3 c) { return fmax(c.x, fmax(c.y, c.z)); }
MLT_INLINE int is_finite3(float3 c) { return isfinite(c.x) && isfinite(c.y) && isfinite(c.z); }
MLT_INLINE float sqr(float x) { return x * x; }
MLT_INLINE float safe_sqrt(float x) { return sqrt(fmax(x, 0.0f)); }

/* Orthonormal basis from a unit normal (Duff et al. 2017, "Building an Orthonormal Basis, Revisited"). */
typedef struct { float3 s, t, n; } Frame;

MLT_INLINE Frame frame_from_normal(float3 n)
{
    Frame f;
    float sign = copysign(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    f.s = (float3)(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    f.t = (float3)(b, sign + n.y * n.y * a, -n.y);
    f.n = n;
    return f;
}
MLT_INLINE float3 frame_to_local(const Frame* f, float3 v) { return (float3)(dot(v, f->s), dot(v, f->t), dot(v, f->n)); }
MLT_INLINE float3 frame_to_world(const Frame* f, float3 v) { return f->s * v.x + f->t * v.y + f->n * v.z; }

#endif
