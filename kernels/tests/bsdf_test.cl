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
__kernel void bsdf_test_sample(MLT_KARGS_bsdf_test_sample)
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
__kernel void bsdf_test_eval(MLT_KARGS_bsdf_test_eval)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    SceneData sc = bsdf_test_scene(mats, texs, texels);
    float pdf;
    float3 f = bsdf_eval(&sc, &sc.materials[mat], (float2)(0.5f, 0.5f), load3(wi, gid), load3(wo, gid), &pdf);
    vstore4((float4)(f, pdf), gid, out);
}

/* in: wi, wo (3 per item); out per item (16): for mode radiance then importance:
 * f rgb (eval_bidir's f cos / |cos|), pdf_fwd, pdf_rev, then sample_mode(wi, u = (0.3, 0.5, 0.5)) weight rgb */
__kernel void bsdf_test_bidir(MLT_KARGS_bsdf_test_bidir)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    SceneData sc = bsdf_test_scene(mats, texs, texels);
    float3 a = vload3(gid, wi), b = vload3(gid, wo);
    __global float* o = out + 16u * gid;
    for (uint mode = 0u; mode < 2u; ++mode) {
        float pf, pr;
        float3 fc = bsdf_eval_bidir(&sc, &sc.materials[mat], (float2)(0.5f, 0.5f), a, b, mode, &pf, &pr);
        float3 f = b.z != 0.0f ? fc / mlt_fabs(b.z) : (float3)(0.0f);
        BsdfSample bs = bsdf_sample_mode(&sc, &sc.materials[mat], (float2)(0.5f, 0.5f), a, u_lobe,
                                         (float2)(0.5f, 0.5f), mode);
        __global float* q = o + 8u * mode;
        q[0] = f.x; q[1] = f.y; q[2] = f.z; q[3] = pf; q[4] = pr;
        q[5] = bs.weight.x; q[6] = bs.weight.y; q[7] = bs.weight.z;
    }
}
