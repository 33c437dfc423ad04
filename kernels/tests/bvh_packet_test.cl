/* Test and bench wrapper of geometry/bvh_packet.h: closest-hit (and any-hit) queries for a
 * batch of rays, 16 per work-item (work-item i: rays 16 i .. 16 i + 15; the last packet
 * partial where n is not a multiple of 16). Same rays and outputs as bvh_test.cl. */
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
#include "geometry/bvh_packet.h"

/* rays: ox oy oz dx dy dz tmax time per ray */
__kernel void bvh_test_packet(MLT_KARGS_bvh_test_packet)
{
    uint first = get_global_id(0) * MLT_PACKET_SIZE;
    if (first >= n) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    uint cnt = min(n - first, MLT_PACKET_SIZE);
    MltLanes16F f[8];
    for (uint l = 0u; l < MLT_PACKET_SIZE; ++l) {
        __global const float* q = rays + 8u * (first + (l < cnt ? l : 0u));   /* idle lanes: a copy of lane 0 */
        for (uint c = 0u; c < 8u; ++c) f[c].s[l] = q[c];
    }
    RayPacket rp;
    rp.ox = f[0].v; rp.oy = f[1].v; rp.oz = f[2].v; rp.dx = f[3].v; rp.dy = f[4].v; rp.dz = f[5].v;
    rp.tmin = (float16)(0.0f); rp.tmax = f[6].v; rp.time = f[7].v;
    HitPacket h = bvh_intersect_packet(&sc, &rp, cnt == MLT_PACKET_SIZE ? MLT_PACKET_ALL : (1u << cnt) - 1u,
                                       (int)any_hit);
    MltLanes16F t; MltLanes16U p;
    t.v = h.t; p.v = h.prim;
    for (uint l = 0u; l < cnt; ++l) {
        out_t[first + l] = p.s[l] == NULL_INDEX ? -1.0f : t.s[l];
        out_prim[first + l] = p.s[l];
    }
}
