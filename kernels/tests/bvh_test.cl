/* Test wrapper: closest-hit (and any-hit) queries for a batch of rays. */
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

/* rays: ox oy oz dx dy dz tmax time per ray */
__kernel void bvh_test_intersect(MLT_KARGS_bvh_test_intersect)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    __global const float* q = rays + 8u * gid;
    Ray r;
    r.o = (float3)(q[0], q[1], q[2]); r.d = (float3)(q[3], q[4], q[5]);
    r.tmin = 0.0f; r.tmax = q[6]; r.time = q[7];
    Hit h = bvh_intersect(&sc, &r, (int)any_hit);
    out_t[gid] = h.prim == NULL_INDEX ? -1.0f : h.t;
    out_prim[gid] = h.prim;
}
