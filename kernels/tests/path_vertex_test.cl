/* Test wrapper for path-vertex storage (kernels/integrators/path_vertex.h): vertex gid built
 * from 24 input words, stored at slot gid of an AoS and of a SoA buffer, loaded back from
 * the other order and stored again (AoS), so the host can compare all three. */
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
#include "integrators/bdpt.h"
#include "integrators/path_vertex.h"

__kernel void path_vertex_test_roundtrip(MLT_KARGS_path_vertex_test_roundtrip)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    __global const float* f = in + 24u * gid;
    PathVertex v;
    v.p = vload3(0, f); v.ng = vload3(1, f); v.ns = vload3(2, f); v.wi = vload3(3, f); v.beta = vload3(4, f);
    v.pdf_fwd = f[15]; v.pdf_rev = f[16]; v.uv = (float2)(f[17], f[18]);
    v.type = (uint)f[19]; v.material = (uint)f[20]; v.light = (uint)f[21];
    v.delta = f[22] > 0.5f; v.infinite = f[23] > 0.5f; v.on_surface = f[22] > 1.5f;
    path_vertex_store(aos, (size_t)gid * MLT_PATH_VERTEX_WORDS, 1, &v);
    path_vertex_store(soa, gid, n, &v);
    PathVertex a = path_vertex_load(soa, gid, n);          /* SoA -> AoS */
    path_vertex_store(back, (size_t)gid * MLT_PATH_VERTEX_WORDS, 1, &a);
}
