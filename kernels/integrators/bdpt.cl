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

/* -D MLT_BDPT_ONLY_S=s or MLT_BDPT_ONLY_T=t (tests): only the strategies with that many
 * light (camera) vertices, unweighted: for t = 1 pure light tracing, for s = 1 path tracing
 * by next-event estimation alone, for s = 0 path tracing by hitting emitters alone. Each is
 * an unbiased estimator of the image (where it can sample the paths) on its own. */
#if defined(MLT_BDPT_ONLY_S) || defined(MLT_BDPT_ONLY_T)
MLT_INLINE int bdpt_strategy_on(uint s, uint t)
{
#ifdef MLT_BDPT_ONLY_S
    if (s != (uint)MLT_BDPT_ONLY_S) return 0;
#endif
#ifdef MLT_BDPT_ONLY_T
    if (t != (uint)MLT_BDPT_ONLY_T) return 0;
#endif
    return 1;
}
#endif

__kernel void bdpt_trace(MLT_KARGS_bdpt_trace)
{
    uint gid = get_global_id(0);
    SceneData sc; MLT_SCENE_INIT(sc);
    uint w = sc.cam->width, npix = w * sc.cam->height;
    if (gid >= npix) return;
    uint key = rng_key(seed, MLT_RNG_BDPT);
    float2 origin = (float2)((float)(gid % w), (float)(gid / w));
    uint bad = 0u;
    int hide = sc.cam->hide_emitters != 0u;
    PathVertex cam[BDPT_CAM_CAP];
    PathVertex light[BDPT_LIGHT_CAP];
    for (uint k = 0u; k < spp; ++k) {
        Pss ps = pss_independent(key, gid, sample_base + k);
        float2 film = origin + pss_get2(&ps, BD_FILM_X);
        float time = pss_get(&ps, BD_TIME);
        uint nc = bdpt_camera_subpath(&sc, &ps, film, time, max_depth, rr_depth, cam);
        uint nl = bdpt_light_subpath(&sc, &ps, world, time, max_depth, rr_depth, light);
        size_t sample = (size_t)k * npix + gid;
        __global float* splats = out_splat + MLT_SPLAT_FLOATS * BDPT_LIGHT_CAP * sample;
        for (uint s = 0u; s < BDPT_LIGHT_CAP; ++s) splat_clear(splats, s);
        float3 L = (float3)(0.0f);
        for (uint t = 1u; t <= nc; ++t) {
            for (uint s = 0u; s <= nl; ++s) {
                uint segments = s + t - 1u;
                if (segments < 1u || segments > max_depth || (s == 1u && t == 1u)) continue;
                if (hide && s == 0u && t == 2u) continue;
#if defined(MLT_BDPT_ONLY_S) || defined(MLT_BDPT_ONLY_T)
                if (!bdpt_strategy_on(s, t)) continue;
#endif
                float weight;
                float2 film_s = film;
                float3 c = bdpt_connect(&sc, &ps, world, time, cam, t, light, s, &weight, &film_s);
#if defined(MLT_BDPT_ONLY_S) || defined(MLT_BDPT_ONLY_T)
                weight = max3(c) > 0.0f ? 1.0f : 0.0f;      /* unweighted; c is 0 where blocked */
#endif
                if (!(weight > 0.0f)) continue;
                c *= weight;
                if (t == 1u) {
                    if (is_finite3(c)) splat_write(splats, s - 1u, film_s, c);
                    else ++bad;
                } else {
                    L += c;
                }
            }
        }
        if (is_finite3(L)) splat_write(out_cam, sample, film, L);
        else { ++bad; splat_clear(out_cam, sample); }
    }
    if (bad) atomic_add(n_nonfinite, bad);
}
