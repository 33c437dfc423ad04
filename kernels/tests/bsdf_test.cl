/* Test wrappers: bsdf_eval / bsdf_sample for a batch of inputs on material `mat`. Only the
 * materials/textures/texels pointers of the SceneData are set. uv = (0.5, 0.5). */
#include "common/portable.h"
#include "common/types.h"
#include "common/math.h"
#include "common/sampling.h"
#include "geometry/scene_data.h"
#include "scene/texture.h"
#include "scene/bsdf.h"

MLT_INLINE SceneData bsdf_test_scene(__global const Material* mats, __global const Texture* texs,
                                     __global const float* texels)
{
    SceneData sc;
    sc.pos0 = 0; sc.pos1 = 0; sc.normals = 0; sc.uvs = 0; sc.tri_vidx = 0; sc.tri_info = 0;
    sc.spheres = 0; sc.nodes = 0; sc.prim_index = 0; sc.blocks = 0; sc.blocks1 = 0; sc.lights = 0; sc.light_cdf = 0;
    sc.env_data = 0; sc.cam = 0;
    sc.materials = mats; sc.textures = texs; sc.texels = texels;
    sc.n_tris = 0u; sc.n_spheres = 0u; sc.n_lights = 0u; sc.env_light = NULL_INDEX;
    return sc;
}

/* in: wi (3 per item), u (u_lobe, u0, u1); out: wo xyz, weight rgb, pdf_w, delta (8 per item) */
__kernel void bsdf_test_sample(__global const Material* mats, __global const Texture* texs,
                               __global const float* texels, uint mat, uint n,
                               __global const float* wi, __global const float* u, __global float* out)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    SceneData sc = bsdf_test_scene(mats, texs, texels);
    float3 w = load3(wi, gid);
    float3 uu = load3(u, gid);
    BsdfSample bs = bsdf_sample(&sc, &sc.materials[mat], (float2)(0.5f, 0.5f), w, uu.x, uu.yz);
    __global float* o = out + 8u * gid;
    o[0] = bs.wo.x; o[1] = bs.wo.y; o[2] = bs.wo.z;
    o[3] = bs.weight.x; o[4] = bs.weight.y; o[5] = bs.weight.z;
    o[6] = bs.pdf_w; o[7] = (float)bs.delta;
}

/* in: wi, wo (3 per item); out: f cos rgb, pdf_w (4 per item) */
__kernel void bsdf_test_eval(__global const Material* mats, __global const Texture* texs,
                             __global const float* texels, uint mat, uint n,
                             __global const float* wi, __global const float* wo, __global float* out)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    SceneData sc = bsdf_test_scene(mats, texs, texels);
    float pdf;
    float3 f = bsdf_eval(&sc, &sc.materials[mat], (float2)(0.5f, 0.5f), load3(wi, gid), load3(wo, gid), &pdf);
    vstore4((float4)(f, pdf), gid, out);
}
