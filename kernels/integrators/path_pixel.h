/* The path tracer's per-pixel loop (integrators/path.h path_sample), shared by its kernels
 * (integrators/path.cl) and by a hooked program's (mlt's side pass, integrators/mlt_side.cl).
 * Needs common/splat.h. */
#ifndef MLT_PATH_PIXEL_H
#define MLT_PATH_PIXEL_H

/* The samples [sample_base, sample_base + spp) of work-item lid's pixel pixel_base + lid.
 * Box filter (out_sum given): the pixel's rgb sum and count of finite samples at
 * out_sum[4 lid ..]; any filter (out_sum 0): one splat record per sample at
 * k * pixel_count + lid of out_rec, a non-finite sample leaving an empty one. Non-finite
 * samples are dropped and counted in n_nonfinite. */
MLT_INLINE void path_trace_pixel(const SceneData* sc, uint lid, uint seed, uint sample_base, uint spp, uint pixel_base,
                                 uint pixel_count, uint max_depth, uint rr_depth MLT_PATH_HOOK_PARAMS,
                                 __global float* out_sum, __global float* out_rec, __global uint* n_nonfinite)
{
    uint gid = pixel_base + lid;
    uint w = sc->cam->width, npix = w * sc->cam->height;
    if (lid >= pixel_count || gid >= npix) return;
    uint key = rng_key(seed, MLT_RNG_PATH);
    float2 origin = (float2)((float)(gid % w), (float)(gid / w));
    float3 sum = (float3)(0.0f);
    uint n = 0u, bad = 0u;
    for (uint k = 0u; k < spp; ++k) {
        Pss ps = pss_independent(key, gid, sample_base + k);
        float2 film;
        float3 L = path_sample(sc, &ps, origin, (float2)(1.0f, 1.0f), max_depth, rr_depth MLT_PATH_HOOK_ARGS, &film);
        if (out_sum) {
            if (is_finite3(L)) { sum += L; ++n; } else ++bad;
        } else {
            size_t slot = (size_t)k * pixel_count + lid;
            if (is_finite3(L)) splat_write(out_rec, slot, film, L);
            else { ++bad; splat_clear(out_rec, slot); }
        }
    }
    if (out_sum) vstore4((float4)(sum, (float)n), lid, out_sum);
    if (bad) atomic_add(n_nonfinite, bad);
}

#endif
