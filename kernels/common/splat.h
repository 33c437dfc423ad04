/* Splat records: MLT_SPLAT_FLOATS floats per record (film x, y in pixels, then r, g, b; the
 * layout is declared in mltcl/device/constants.py SPLAT and read on the host by
 * SPLAT.kept()). An empty slot, or a sample dropped as non-finite, has x = MLT_SPLAT_EMPTY
 * (NaN); the host skips it. */
#ifndef MLT_SPLAT_H
#define MLT_SPLAT_H

MLT_INLINE void splat_write(__global float* rec, size_t slot, float2 film, float3 L)
{
    __global float* r = rec + MLT_SPLAT_FLOATS * slot;
    r[MLT_SPLAT_X] = film.x; r[MLT_SPLAT_Y] = film.y;
    r[MLT_SPLAT_R] = L.x; r[MLT_SPLAT_G] = L.y; r[MLT_SPLAT_B] = L.z;
}

/* Only x is written: the host reads nothing else of an empty record. */
MLT_INLINE void splat_clear(__global float* rec, size_t slot)
{
    rec[MLT_SPLAT_FLOATS * slot + MLT_SPLAT_X] = MLT_SPLAT_EMPTY;
}

/* The 2 n_iter + 1 record slots of chain c in a Metropolis launch (one per state recorded:
 * a proposal and a flushed state per iteration, the last state at the end), cleared. */
MLT_INLINE __global float* splat_chain_records(__global float* rec, uint c, uint n_iter)
{
    uint n_slots = 2u * n_iter + 1u;
    __global float* my_rec = rec + (size_t)MLT_SPLAT_FLOATS * n_slots * c;
    for (uint s = 0u; s < n_slots; ++s) splat_clear(my_rec, s);
    return my_rec;
}

#endif
