/* First-hit AOVs (Mitsuba 3's `aov` integrator): per pixel, the means over `spp` camera rays
 * (jittered in the pixel, box filter; lens and shutter sampled) of the albedo (pi times the
 * BSDF at normal exit, Mitsuba's eval_diffuse_reflectance), the shading normal (world space)
 * and the depth (distance along the ray; 0 where the ray leaves the scene), independent of
 * the integrator. Parameters: MLT_KARGS_aov_first_hit (mltcl/device/kernel_args.py). */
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

__kernel MLT_KERNEL_HINT void aov_first_hit(MLT_KARGS_aov_first_hit)
{
    uint gid = get_global_id(0);
    SceneData sc; MLT_SCENE_INIT(sc);
    uint w = sc.cam->width, npix = w * sc.cam->height;
    if (gid >= npix) return;
    uint key = rng_key(seed, MLT_RNG_AOV);
    float2 origin = (float2)((float)(gid % w), (float)(gid / w));
    float3 albedo = (float3)(0.0f), normal = (float3)(0.0f);
    float depth = 0.0f;
    for (uint k = 0u; k < spp; ++k) {
        float4 u = rng_float4(key, gid, k, 0u);          /* film x, y, lens u, v */
        float u_time = rng_float(key, gid, k, 4u);
        Ray r = camera_ray(sc.cam, origin + (float2)(u.x, u.y), (float2)(u.z, u.w), u_time);
        Hit h = bvh_intersect(&sc, &r, 0);
        if (h.prim == NULL_INDEX) continue;
        Surface s = surface_at(&sc, &r, &h);
        __global const Material* m = &sc.materials[s.material];
        float pdf_w;
        float3 f = bsdf_eval(&sc, m, s.uv, frame_to_local(&s.frame, -r.d), (float3)(0.0f, 0.0f, 1.0f), &pdf_w);
        if (is_finite3(f)) albedo += f * MLT_PI;
        normal += s.ns;
        depth += h.t;
    }
    float inv = 1.0f / (float)max(spp, 1u);
    __global float* o = out + (size_t)gid * MLT_AOV_NFLOATS;
    o[MLT_AOV_ALBEDO_R] = albedo.x * inv; o[MLT_AOV_ALBEDO_G] = albedo.y * inv; o[MLT_AOV_ALBEDO_B] = albedo.z * inv;
    o[MLT_AOV_NORMAL_X] = normal.x * inv; o[MLT_AOV_NORMAL_Y] = normal.y * inv; o[MLT_AOV_NORMAL_Z] = normal.z * inv;
    o[MLT_AOV_DEPTH] = depth * inv;
}
