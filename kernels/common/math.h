/* Vector helpers. Memory holds plain float[3] (vload3/vstore3); registers use float3. */
#ifndef MLT_MATH_H
#define MLT_MATH_H

/* Scalar sqrt, 1/sqrt, fabs, fmax, fmin, copysign, isfinite: Clang's inline builtins where
 * the compiler has them (MLT_SCALAR_BUILTINS, portable.h), else OpenCL's. */
#ifdef MLT_SCALAR_BUILTINS
#define MLT_SCALAR(opencl, builtin) builtin
#else
#define MLT_SCALAR(opencl, builtin) opencl
#endif
MLT_INLINE float mlt_sqrt(float x) { return MLT_SCALAR(sqrt, __builtin_sqrtf)(x); }
MLT_INLINE float mlt_rsqrt(float x) { return MLT_SCALAR(rsqrt(x), 1.0f / __builtin_sqrtf(x)); }
MLT_INLINE float mlt_fabs(float x) { return MLT_SCALAR(fabs, __builtin_fabsf)(x); }
MLT_INLINE float mlt_fmax(float a, float b) { return MLT_SCALAR(fmax, __builtin_fmaxf)(a, b); }
MLT_INLINE float mlt_fmin(float a, float b) { return MLT_SCALAR(fmin, __builtin_fminf)(a, b); }
MLT_INLINE float mlt_copysign(float a, float b) { return MLT_SCALAR(copysign, __builtin_copysignf)(a, b); }
MLT_INLINE int mlt_isfinite(float x) { return MLT_SCALAR(isfinite, __builtin_isfinite)(x); }
/* Index of the lowest set bit of x != 0 (OpenCL C 1.2 has no ctz: popcount of the bits below it). */
#ifdef MLT_SCALAR_BUILTINS
#if __has_builtin(__builtin_ctz)
#define MLT_HAS_CTZ 1
#endif
#endif
#ifdef MLT_HAS_CTZ
MLT_INLINE uint mlt_ctz(uint x) { return (uint)__builtin_ctz(x); }
#else
MLT_INLINE uint mlt_ctz(uint x) { return popcount((x & (0u - x)) - 1u); }
#endif

/* PoCL 3.0 calls vload3, dot, cross, length and normalize out of line (together ~10% of a
 * path in perf), so the kernels use these inline forms; normalize/length skip the builtins'
 * rescaling of huge or tiny vectors, which no direction or normal here needs. */
MLT_INLINE float mlt_dot(float3 a, float3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
MLT_INLINE float3 mlt_cross(float3 a, float3 b)
{
    return (float3)(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
MLT_INLINE float mlt_length(float3 a) { return mlt_sqrt(mlt_dot(a, a)); }
MLT_INLINE float3 mlt_normalize(float3 a) { return a * (1.0f / mlt_sqrt(mlt_dot(a, a))); }

/* h of an edge of length d for mlt's short-edge split, d0 > 0 (path_space_split.h
 * path_short_edge_h): smoothstep(d / d0), 3 d^2 / d0^2 near 0, 1 from d0 on. */
MLT_INLINE float short_edge_h(float d, float d0)
{
    float x = d / d0;
    return x >= 1.0f ? 1.0f : x * x * (3.0f - 2.0f * x);
}

MLT_INLINE float3 load3(__global const float* p, uint i) { p += 3u * i; return (float3)(p[0], p[1], p[2]); }
MLT_INLINE float3 arr3(const float* a) { return (float3)(a[0], a[1], a[2]); }
MLT_INLINE float3 garr3(__global const float* a) { return (float3)(a[0], a[1], a[2]); }
MLT_INLINE float3 carr3(__constant const float* a) { return (float3)(a[0], a[1], a[2]); }

/* floor, inline (PoCL 3.0 calls floor out of line: ~7% of a PSSMLT mutation in perf); a
 * float of magnitude 2^23 or more is an integer already. */
MLT_INLINE float mlt_floor(float x)
{
    if (!(x < 8388608.0f && x > -8388608.0f)) return x;
    float t = (float)(int)x;
    return t > x ? t - 1.0f : t;
}

/* mlt_floor on four values at once (SIMD), lane for lane the same operations. Here and in
 * pss.h, vector ?: rather than select(), which PoCL 3.0 calls out of line. */
MLT_INLINE float4 mlt_floor4(float4 x)
{
    int4 small = x < (float4)(8388608.0f) && x > (float4)(-8388608.0f);
    float4 t = convert_float4(convert_int4(small ? x : (float4)(0.0f)));
    return small ? (t > x ? t - 1.0f : t) : x;
}

/* e^-y for y >= 0 on four values at once (SIMD; PoCL 3.0 calls exp out of line: ~10% of a
 * PSSMLT mutation in perf): e^-y = 2^-k e^-g with t = y log2(e), k = floor(t), g = (t - k)
 * ln 2 in [0, ln 2), e^-g by its Taylor polynomial of degree 8 (remainder below 1.1e-7).
 * Relative error about 1e-6 for y <= 20 (t - k loses the bits of k), up to 8e-6 near the end
 * of the range: ample for the small step's size (pss.h), whose symmetry holds for any fixed
 * map of xi. */
MLT_INLINE float4 mlt_exp_neg4(float4 y)
{
    float4 t = y * 1.44269504f;
    int4 ok = t < (float4)(126.0f);
    int4 k = convert_int4(ok ? t : (float4)(0.0f));
    float4 g = (t - convert_float4(k)) * 0.693147181f;
    float4 e = 1.0f - g * (1.0f - g * (1.0f / 2.0f - g * (1.0f / 6.0f - g * (1.0f / 24.0f - g * (1.0f / 120.0f
               - g * (1.0f / 720.0f - g * (1.0f / 5040.0f - g * (1.0f / 40320.0f))))))));
    return ok ? e * as_float4((127 - k) << 23) : (float4)(0.0f);
}

MLT_INLINE float luminance(float3 c) { return 0.212671f * c.x + 0.715160f * c.y + 0.072169f * c.z; }
MLT_INLINE float max3(float3 c) { return mlt_fmax(c.x, mlt_fmax(c.y, c.z)); }
MLT_INLINE int is_finite3(float3 c) { return mlt_isfinite(c.x) && mlt_isfinite(c.y) && mlt_isfinite(c.z); }
MLT_INLINE float sqr(float x) { return x * x; }
MLT_INLINE float safe_sqrt(float x) { return mlt_sqrt(mlt_fmax(x, 0.0f)); }

/* Orthonormal basis from a unit normal (Duff et al. 2017, "Building an Orthonormal Basis, Revisited"). */
typedef struct { float3 s, t, n; } Frame;

MLT_INLINE Frame frame_from_normal(float3 n)
{
    Frame f;
    float sign = mlt_copysign(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    f.s = (float3)(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    f.t = (float3)(b, sign + n.y * n.y * a, -n.y);
    f.n = n;
    return f;
}
MLT_INLINE float3 frame_to_local(const Frame* f, float3 v) { return (float3)(mlt_dot(v, f->s), mlt_dot(v, f->t), mlt_dot(v, f->n)); }
MLT_INLINE float3 frame_to_world(const Frame* f, float3 v) { return f->s * v.x + f->t * v.y + f->n * v.z; }

/* sin and cos of a in [-pi/4, pi/4] from Taylor polynomials (remainders below 3e-9 and
 * 2e-10, under half an ulp), avoiding the library's general argument reduction (PoCL 3.0
 * spends ~7% of a path in sin/cos). Returns (sin a, cos a). */
MLT_INLINE float2 mlt_sincos_quarter(float a)
{
    float a2 = a * a;
    float s = a * (1.0f + a2 * (-1.0f / 6.0f + a2 * (1.0f / 120.0f + a2 * (-1.0f / 5040.0f + a2 * (1.0f / 362880.0f)))));
    float c = 1.0f + a2 * (-0.5f + a2 * (1.0f / 24.0f + a2 * (-1.0f / 720.0f + a2 * (1.0f / 40320.0f
              + a2 * (-1.0f / 3628800.0f)))));
    return (float2)(s, c);
}

/* (sin, cos) of 2 pi u for any finite u: the quadrant is taken off u exactly, the rest
 * (|2 pi f| <= pi/4) goes to mlt_sincos_quarter. */
MLT_INLINE float2 mlt_sincos_2pi(float u)
{
    float q = mlt_floor(4.0f * u + 0.5f);
    float2 sc = mlt_sincos_quarter(2.0f * MLT_PI * (u - 0.25f * q));
    int k = (int)(q - 4.0f * mlt_floor(0.25f * q));
    if (k == 1) return (float2)(sc.y, -sc.x);
    if (k == 2) return (float2)(-sc.x, -sc.y);
    if (k == 3) return (float2)(-sc.y, sc.x);
    return sc;
}

#endif
