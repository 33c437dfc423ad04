/* Counter-based random numbers: a value is a pure function of (key, stream, index, dim),
 * integer math only, so PoCL and GPU drivers draw the same stream and any chain or pixel
 * sample can be replayed. Hash: pcg4d (Jarzynski & Olano, "Hash Functions for GPU
 * Rendering", JCGT 2020). */
#ifndef MLT_RNG_H
#define MLT_RNG_H

MLT_INLINE uint4 rng_pcg4d(uint4 v)
{
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    v ^= v >> 16u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    return v;
}

/* 24 random bits -> [0, 1): never returns 1.0f. */
MLT_INLINE float rng_to_float(uint x) { return (float)(x >> 8) * 0x1p-24f; }

MLT_INLINE float rng_float(uint key, uint stream, uint index, uint dim)
{
    /* two rounds: the first decorrelates neighbouring keys before the counter mixes in */
    uint4 h = rng_pcg4d((uint4)(key, stream, index, dim));
    h = rng_pcg4d(h ^ (uint4)(0x9e3779b9u, 0x85ebca6bu, 0xc2b2ae35u, 0x27d4eb2fu));
    return rng_to_float(h.x);
}

/* Four independent values from one hash: PSS coordinates 4g .. 4g+3 (group g) use counter
 * 0x80000000 + g. Besides tests, rng_float serves only the Metropolis engine's control dims
 * 0xfffffff0/1, which a group would reach only for g >= 0x7ffffff0: never, for any real
 * primary-sample layout. */
MLT_INLINE float4 rng_float4(uint key, uint stream, uint index, uint group)
{
    uint4 h = rng_pcg4d((uint4)(key, stream, index, group | 0x80000000u));
    h = rng_pcg4d(h ^ (uint4)(0x9e3779b9u, 0x85ebca6bu, 0xc2b2ae35u, 0x27d4eb2fu));
    return (float4)(rng_to_float(h.x), rng_to_float(h.y), rng_to_float(h.z), rng_to_float(h.w));
}

MLT_INLINE float float4_get(float4 v, uint j) { return j == 0u ? v.x : j == 1u ? v.y : j == 2u ? v.z : v.w; }

/* Purposes MLT_RNG_* (common/constants.h), mixed into the key so bootstrap, chains and path
 * tracing never share numbers. */
MLT_INLINE uint rng_key(uint seed, uint purpose) { return rng_pcg4d((uint4)(seed, purpose, 0u, 0u)).x; }

#endif
