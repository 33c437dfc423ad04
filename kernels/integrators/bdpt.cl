/* Bidirectional path tracing entry point (kernels/integrators/bdpt.h). One work-item per
 * pixel; each launch adds `spp` samples with indices [sample_base, sample_base + spp).
 * Per sample: one splat record (common/splat.h) of the strategies with t >= 2 at the
 * sample's own film position, and BDPT_LIGHT_CAP records of the light-tracing strategies
 * (t = 1) at the film positions they reach. Unused records and non-finite ones (counted)
 * are empty and dropped on the host. */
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
#include "scene/emission.h"
#include "scene/texture.h"
#include "scene/bsdf.h"
#include "integrators/pss.h"
#include "common/splat.h"
#include "integrators/bdpt.h"
#ifdef MLT_BDPT_MANIFOLD_NEE
#include "integrators/path_split_vertex.h"
#include "integrators/manifold.h"
#include "integrators/bdpt_manifold.h"
#endif
#include "integrators/bdpt_sample.h"

__kernel MLT_KERNEL_HINT void bdpt_trace(MLT_KARGS_bdpt_trace)
{
    SceneData sc; MLT_SCENE_INIT(sc);
    bdpt_trace_pixel(&sc, get_global_id(0), pixel_base, pixel_count, world, seed, sample_base, spp, max_depth,
                     rr_depth, out_cam, out_splat, 0, 0, 0, 0, n_nonfinite);
}

/* The same samples as bdpt_trace, plus the per-strategy images. */
__kernel MLT_KERNEL_HINT void bdpt_trace_strategies(MLT_KARGS_bdpt_trace_strategies)
{
    SceneData sc; MLT_SCENE_INIT(sc);
    bdpt_trace_pixel(&sc, get_global_id(0), pixel_base, pixel_count, world, seed, sample_base, spp, max_depth,
                     rr_depth, out_cam, out_splat, out_strat, out_splat_uw, 0, 0, n_nonfinite);
}

/* The same samples as bdpt_trace, plus each sample's luminance per path length (out_len),
 * weighted by importance at each contribution's pixel when use_importance. */
__kernel MLT_KERNEL_HINT void bdpt_trace_lengths(MLT_KARGS_bdpt_trace_lengths)
{
    SceneData sc; MLT_SCENE_INIT(sc);
    bdpt_trace_pixel(&sc, get_global_id(0), pixel_base, pixel_count, world, seed, sample_base, spp, max_depth,
                     rr_depth, out_cam, out_splat, 0, 0, out_len, use_importance ? importance : 0, n_nonfinite);
}
