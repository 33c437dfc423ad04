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

/* rng_float4 of the four groups g0 .. g0 + 3 at once, transposed: lane j of x, y, z, w is
 * the state of group g0 + j, so each pcg4d step is one SIMD multiply for all four groups
 * instead of four serial scalar chains. Returns, per group j, coordinates 4 (g0 + j) + c in
 * out[4 j + c]: bit for bit what rng_float4(key, stream, index, g0 + j) gives. */
MLT_INLINE void rng_float4_x4(uint key, uint stream, uint index, uint g0, float* out)
{
    uint4 x = (uint4)(key), y = (uint4)(stream), z = (uint4)(index);
    uint4 w = ((uint4)(g0) + (uint4)(0u, 1u, 2u, 3u)) | (uint4)(0x80000000u);
    for (int round = 0; round < 2; ++round) {
        if (round) { x ^= (uint4)(0x9e3779b9u); y ^= (uint4)(0x85ebca6bu); z ^= (uint4)(0xc2b2ae35u); w ^= (uint4)(0x27d4eb2fu); }
        x = x * 1664525u + 1013904223u; y = y * 1664525u + 1013904223u;
        z = z * 1664525u + 1013904223u; w = w * 1664525u + 1013904223u;
        x += y * w; y += z * x; z += x * y; w += y * z;
        x ^= x >> 16u; y ^= y >> 16u; z ^= z >> 16u; w ^= w >> 16u;
        x += y * w; y += z * x; z += x * y; w += y * z;
    }
    float4 fx = convert_float4(x >> 8u) * 0x1p-24f, fy = convert_float4(y >> 8u) * 0x1p-24f;
    float4 fz = convert_float4(z >> 8u) * 0x1p-24f, fw = convert_float4(w >> 8u) * 0x1p-24f;
    out[0] = fx.x; out[1] = fy.x; out[2] = fz.x; out[3] = fw.x;
    out[4] = fx.y; out[5] = fy.y; out[6] = fz.y; out[7] = fw.y;
    out[8] = fx.z; out[9] = fy.z; out[10] = fz.z; out[11] = fw.z;
    out[12] = fx.w; out[13] = fy.w; out[14] = fz.w; out[15] = fw.w;
}

MLT_INLINE float float4_get(float4 v, uint j) { return j == 0u ? v.x : j == 1u ? v.y : j == 2u ? v.z : v.w; }

/* Purposes MLT_RNG_* (common/constants.h), mixed into the key so bootstrap, chains and path
 * tracing never share numbers. */
MLT_INLINE uint rng_key(uint seed, uint purpose) { return rng_pcg4d((uint4)(seed, purpose, 0u, 0u)).x; }

#endif
