/* Test wrapper for emission sampling (kernels/scene/emission.h): one emitted ray per row of
 * uniform numbers, with the densities the sample reports and those the query functions
 * give back for it (light subpaths and BDPT's MIS use both). */
#include "common/portable.h"
#include "common/types.h"
#include "common/rng.h"
#include "common/math.h"
#include "common/sampling.h"
#include "geometry/scene_data.h"
#include "geometry/ray.h"
#include "geometry/triangle.h"
#include "geometry/sphere.h"
#include "scene/lights.h"
#include "scene/emission.h"

/* u: 5 per sample (selection, position 2, direction 2) -> out: 16 per sample:
 * p (3), n_e (3), d (3), luminance of Le, pdf_pos, pdf_dir, light index, flags
 * (1 delta position, 2 infinite), pdf_origin query, pdf_dir query */
__kernel void emission_test_sample(MLT_KARGS_emission_test_sample)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    __global const float* q = u + 5u * gid;
    EmissionSample es = light_sample_emission(&sc, 0.0f, world, q[0], (float2)(q[1], q[2]), (float2)(q[3], q[4]));
    __global float* o = out + 16u * gid;
    o[0] = es.p.x; o[1] = es.p.y; o[2] = es.p.z;
    o[3] = es.n_e.x; o[4] = es.n_e.y; o[5] = es.n_e.z;
    o[6] = es.d.x; o[7] = es.d.y; o[8] = es.d.z;
    o[9] = luminance(es.Le); o[10] = es.pdf_pos; o[11] = es.pdf_dir;
    o[12] = (float)es.light; o[13] = (float)((es.delta_pos ? 1 : 0) | (es.infinite ? 2 : 0));
    o[14] = es.light == NULL_INDEX ? 0.0f : light_pdf_origin(&sc, es.light, -es.d, 0.0f);
    o[15] = es.light == NULL_INDEX ? 0.0f : light_pdf_dir(&sc, es.light, es.n_e, es.d, world);
}
