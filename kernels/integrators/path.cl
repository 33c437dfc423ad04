/* Path tracing entry points. One work-item per pixel of [pixel_base, pixel_base +
 * pixel_count); each launch adds `spp` samples with indices [sample_base, sample_base +
 * spp), written at the work-item's index. Non-finite samples are dropped and counted.
 * Parameters: MLT_KARGS_* declared in mltcl/device/kernel_args.py (bound by name on the host). */
#include "common/portable.h"
#include "common/types.h"
#include "common/rng.h"
#include "common/math.h"
#include "common/sampling.h"
#include "geometry/scene_data.h"
#include "geometry/ray.h"
#include "geometry/triangle.h"
#include "geometry/sphere.h"
#include "geometry/bvh.h"
#include "scene/surface.h"
#include "scene/camera.h"
#include "scene/lights.h"
#include "scene/texture.h"
#include "scene/bsdf.h"
#include "integrators/pss.h"
#include "integrators/manifold.h"
#include "integrators/path.h"
#include "common/splat.h"

/* Box filter: per-pixel sums (rgb, count of finite samples) accumulated by the host. */
__kernel MLT_KERNEL_HINT void path_trace_pixels(MLT_KARGS_path_trace_pixels)   /* out_sum: r, g, b, n per pixel */
{
    uint lid = get_global_id(0), gid = pixel_base + lid;
    SceneData sc; MLT_SCENE_INIT(sc);
    uint w = sc.cam->width, npix = w * sc.cam->height;
    if (lid >= pixel_count || gid >= npix) return;
    uint key = rng_key(seed, MLT_RNG_PATH);
    float2 origin = (float2)((float)(gid % w), (float)(gid / w));
    float3 sum = (float3)(0.0f);
    uint n = 0u, bad = 0u;
    for (uint k = 0u; k < spp; ++k) {
        Pss ps = pss_independent(key, gid, sample_base + k);
        float2 film;
        float3 L = path_sample(&sc, &ps, origin, (float2)(1.0f, 1.0f), max_depth, rr_depth, short_edge, &film);
        if (is_finite3(L)) { sum += L; ++n; } else ++bad;
    }
    vstore4((float4)(sum, (float)n), lid, out_sum);
    if (bad) atomic_add(n_nonfinite, bad);
}

/* Any filter: one splat record per sample (common/splat.h); a non-finite sample leaves an
 * empty record, dropped on the host. */
__kernel MLT_KERNEL_HINT void path_trace_records(MLT_KARGS_path_trace_records)
{
    uint lid = get_global_id(0), gid = pixel_base + lid;
    SceneData sc; MLT_SCENE_INIT(sc);
    uint w = sc.cam->width, npix = w * sc.cam->height;
    if (lid >= pixel_count || gid >= npix) return;
    uint key = rng_key(seed, MLT_RNG_PATH);
    float2 origin = (float2)((float)(gid % w), (float)(gid / w));
    uint bad = 0u;
    for (uint k = 0u; k < spp; ++k) {
        Pss ps = pss_independent(key, gid, sample_base + k);
        float2 film;
        float3 L = path_sample(&sc, &ps, origin, (float2)(1.0f, 1.0f), max_depth, rr_depth, short_edge, &film);
        size_t slot = (size_t)k * pixel_count + lid;
        if (is_finite3(L)) splat_write(out_rec, slot, film, L);
        else { ++bad; splat_clear(out_rec, slot); }
    }
    if (bad) atomic_add(n_nonfinite, bad);
}
