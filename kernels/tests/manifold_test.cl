/* Test wrapper for the specular-manifold solver (kernels/integrators/manifold.h): one chain
 * connection per query, from a point x0 (geometric normal ng0) to a light point y (normal ny);
 * built with -D MLT_MFTEST_LIFT, x0 reflects on the side of ng0 (lifted seeds). */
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
#include "scene/lights.h"
#include "scene/texture.h"
#include "scene/bsdf.h"
#include "integrators/manifold.h"

/* q: 12 per query (x0, ng0, y, ny) -> out: MLT_MFTEST_FLOATS per query (common/constants.h);
 * light: the light index y lies on, for the area density (NULL_INDEX: none). */
__kernel MLT_KERNEL_HINT void manifold_test_connect(MLT_KARGS_manifold_test_connect)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    __global const float* a = q + 12u * gid;
    float3 x0 = (float3)(a[0], a[1], a[2]), ng0 = (float3)(a[3], a[4], a[5]);
    float3 y = (float3)(a[6], a[7], a[8]), ny = (float3)(a[9], a[10], a[11]);
    __global float* o = out + MLT_MFTEST_FLOATS * gid;
    for (uint i = 0u; i < MLT_MFTEST_FLOATS; ++i) o[i] = 0.0f;
    MfChain ch;
    float J = 0.0f;
#ifdef MLT_MFTEST_LIFT      /* x0 reflects on the side of ng0: lifted seeds (mf_seed) */
    int ok = mf_connect_lift(&sc, x0, ng0, ng0, y, ny, 0.0f, (int)k_max, 0, 0, &ch, &J);
#else
    int ok = mf_connect(&sc, x0, ng0, y, ny, 0.0f, (int)k_max, 0, 0, &ch, &J);
#endif
    o[MLT_MFTEST_OK] = (float)ok;
    o[MLT_MFTEST_K] = (float)ch.k;
    if (!ok) return;
    o[MLT_MFTEST_J] = J;
    o[MLT_MFTEST_PDF_LIGHT] = light == NULL_INDEX ? 0.0f : mf_light_pdf_area(&sc, light, x0, y, ny, 0.0f);
    float sel;
    float3 t = mf_throughput(&sc, &ch, x0, y, &sel);
    o[MLT_MFTEST_SEL] = sel;
    o[MLT_MFTEST_T_R] = t.x; o[MLT_MFTEST_T_G] = t.y; o[MLT_MFTEST_T_B] = t.z;
    for (int i = 0; i < ch.k; ++i) {
        o[MLT_MFTEST_P0X + 3 * i] = ch.v[i].p.x;
        o[MLT_MFTEST_P0X + 3 * i + 1] = ch.v[i].p.y;
        o[MLT_MFTEST_P0X + 3 * i + 2] = ch.v[i].p.z;
    }
}
