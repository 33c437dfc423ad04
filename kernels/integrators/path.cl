/* Path tracing entry points. One work-item per pixel of [pixel_base, pixel_base +
 * pixel_count); each launch adds `spp` samples with indices [sample_base, sample_base +
 * spp), written at the work-item's index. Non-finite samples are dropped and counted.
 * Parameters: MLT_KARGS_* declared in mltcl/device/kernel_args.py (bound by name on the host). */
#define MLT_INLINE_SHADING 1      /* common/portable.h */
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
#include "integrators/path_pixel.h"

/* MLT_PATH_SUMS_ONLY / MLT_PATH_RECORDS_ONLY: a program of one of the two kernels (each
 * inlines the whole path tracer: one is half the compile). */
#ifndef MLT_PATH_RECORDS_ONLY
/* Box filter: per-pixel sums (rgb, count of finite samples) accumulated by the host. */
__kernel MLT_KERNEL_HINT void path_trace_pixels(MLT_KARGS_path_trace_pixels)   /* out_sum: r, g, b, n per pixel */
{
    SceneData sc; MLT_SCENE_INIT(sc);
    path_trace_pixel(&sc, get_global_id(0), seed, sample_base, spp, pixel_base, pixel_count, max_depth, rr_depth,
                     out_sum, 0, n_nonfinite);
}
#endif

#ifndef MLT_PATH_SUMS_ONLY
/* Any filter: one splat record per sample (common/splat.h); a non-finite sample leaves an
 * empty record, dropped on the host. */
__kernel MLT_KERNEL_HINT void path_trace_records(MLT_KARGS_path_trace_records)
{
    SceneData sc; MLT_SCENE_INIT(sc);
    path_trace_pixel(&sc, get_global_id(0), seed, sample_base, spp, pixel_base, pixel_count, max_depth, rr_depth,
                     0, out_rec, n_nonfinite);
}
#endif
