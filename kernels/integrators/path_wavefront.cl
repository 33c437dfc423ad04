/* The wavefront path tracer for the scenes mltcl/integrators/wavefront.py qualifies
 * (triangles and spheres without motion or normal maps, diffuse and smooth conductor and
 * dielectric BSDFs without textures, triangle area lights, the box filter): path_li (integrators/path.h) split into kernels over a queue of
 * paths, each path's radiance bit for bit the megakernel's (but where a ray meets the edge
 * two triangles share: mltcl/integrators/wavefront.py) and the pixel sums those of
 * path_trace_pixels. A launch's paths, rendered in chunks of at most cap (one queue each), are the samples [sample_base, sample_base + spp) of
 * the pixels [pixel_base, pixel_base + pixel_count): path p is sample sample_base + p /
 * pixel_count of pixel pixel_base + p % pixel_count, its radiance at radiance[3 p ..].
 * Per vertex (the host loops while paths are left):
 *   pwf_trace    closest hits of the queue's rays, 16 per work-item (geometry/bvh_packet.h)
 *   pwf_shade    path_li's loop body (integrators/path_wavefront.h wf_shade_scalar): emission
 *                with MIS, the light sample's shadow ray and pending contribution, the BSDF
 *                sample and roulette; alive: 1 where the path goes on
 *   pwf_count, pwf_scan, pwf_lists, pwf_gather  live paths into the next queue, in order
 *                (their number at counters[0]), the radiance of ended ones into `radiance`,
 *                the list of the paths with a shadow ray (counters[1]) and where each
 *                path's contribution goes (a live path's next-queue state or an ended
 *                path's radiance)
 *   pwf_shadow   any hit of the listed shadow rays, 16 per work-item, adding a * c where
 *                unoccluded (each place gets at most one per vertex)
 * then pwf_accumulate sums each pixel's samples in sample order as path_trace_pixel does.
 * Queues are SoA with the stride cap (WF_AOS 0). Parameters: MLT_KARGS_pwf_* in
 * mltcl/device/kernel_args.py. */
#define MLT_INLINE_SHADING 1      /* common/portable.h */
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
#include "scene/surface.h"
#include "scene/camera.h"
#include "scene/lights.h"
#include "scene/texture.h"
#include "scene/bsdf.h"
#include "integrators/pss.h"
#include "integrators/path.h"
#include "integrators/path_wavefront.h"

#if WF_PACKET != MLT_PACKET_SIZE
#error "the host's rays per packet (-D WF_PACKET, mltcl/device/kernel_args.py) are not geometry/bvh_packet.h's"
#endif

/* Camera rays of the launch's paths [first, first + count) into queue places [0, count):
 * path_sample's film position and camera_ray for a pinhole camera, in scalars for the
 * work-item vectoriser (path_wavefront.h's V3; the same operations, so the same rays) */
__kernel void pwf_camera(MLT_KARGS_pwf_camera)
{
    uint i = get_global_id(0);
    if (i >= count) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    __global const Camera* cam = sc.cam;
    __global float* st = state;
    uint n = cap;
    uint w = cam->width;
    uint p = first + i, gid = pixel_base + p % pixel_count, smp = sample_base + p / pixel_count;
    uint key = rng_key(seed, MLT_RNG_PATH);
    float u0, u1, u2, u3, u4, u5, u6, u7;
    wf_rng_group(key, gid, smp, 0u, &u0, &u1, &u2, &u3);
    wf_rng_group(key, gid, smp, 1u, &u4, &u5, &u6, &u7);
    float fx = (float)(gid % w) + u0 * 1.0f, fy = (float)(gid / w) + u1 * 1.0f;   /* film_origin + u * film_scale */
    float x = (1.0f - 2.0f * fx / (float)cam->width) * cam->tan_half_x;
    float y = (1.0f - 2.0f * fy / (float)cam->height) * cam->tan_half_y;
    V3 d = v3_normalize(v3(x, y, 1.0f));
    V3 pos = v3_g(cam->pos), ax = v3_g(cam->axis_x), ay = v3_g(cam->axis_y), az = v3_g(cam->axis_z);
    V3 o = v3(pos.x + ax.x * 0.0f + ay.x * 0.0f, pos.y + ax.y * 0.0f + ay.y * 0.0f, pos.z + ax.z * 0.0f + ay.z * 0.0f);
    V3 rd = v3_normalize(v3(ax.x * d.x + ay.x * d.y + az.x * d.z, ax.y * d.x + ay.y * d.y + az.y * d.z,
                            ax.z * d.x + ay.z * d.y + az.z * d.z));
    WF_ST(WF_S_O) = o.x; WF_ST(WF_S_O + 1) = o.y; WF_ST(WF_S_O + 2) = o.z;
    WF_ST(WF_S_D) = rd.x; WF_ST(WF_S_D + 1) = rd.y; WF_ST(WF_S_D + 2) = rd.z;
    WF_ST(WF_S_TMIN) = cam->near_clip / d.z; WF_ST(WF_S_TMAX) = cam->far_clip / d.z; WF_ST(WF_S_TIME) = u4;
    WF_ST(WF_S_BETA) = 1.0f; WF_ST(WF_S_BETA + 1) = 1.0f; WF_ST(WF_S_BETA + 2) = 1.0f;
    WF_ST(WF_S_L) = 0.0f; WF_ST(WF_S_L + 1) = 0.0f; WF_ST(WF_S_L + 2) = 0.0f;
    WF_ST(WF_S_ETA) = 1.0f; WF_ST(WF_S_PREV_PDF) = 1.0f; WF_ST(WF_S_PREV_DELTA) = 1.0f;
    WF_ST(WF_S_PREV_P) = o.x; WF_ST(WF_S_PREV_P + 1) = o.y; WF_ST(WF_S_PREV_P + 2) = o.z;
    WF_ST(WF_S_PIXEL) = as_float(gid); WF_ST(WF_S_SAMPLE) = as_float(smp);
    (void)u2; (void)u3; (void)u5; (void)u6; (void)u7;
}

/* 16 rays of an SoA buffer q of stride n (their fields from the words o, d, tmin (NULL_INDEX:
 * 0), tmax, time): lane l the record first + l, or idx[first + l] where idx is given; idle
 * lanes a copy of the first */
MLT_INLINE RayPacket pwf_packet(__global const float* q, __global const uint* idx, uint o, uint d, uint tmin, uint tmax,
                                uint time, uint first, uint cnt, uint n)
{
    MltLanes16F f[9];
    for (uint l = 0u; l < MLT_PACKET_SIZE; ++l) {
        size_t r = first + (l < cnt ? l : 0u);
        if (idx) r = idx[r];
        f[0].s[l] = q[(size_t)o * n + r]; f[1].s[l] = q[(size_t)(o + 1u) * n + r];
        f[2].s[l] = q[(size_t)(o + 2u) * n + r];
        f[3].s[l] = q[(size_t)d * n + r]; f[4].s[l] = q[(size_t)(d + 1u) * n + r];
        f[5].s[l] = q[(size_t)(d + 2u) * n + r];
        f[6].s[l] = tmin == NULL_INDEX ? 0.0f : q[(size_t)tmin * n + r];
        f[7].s[l] = q[(size_t)tmax * n + r]; f[8].s[l] = q[(size_t)time * n + r];
    }
    RayPacket rp;
    rp.ox = f[0].v; rp.oy = f[1].v; rp.oz = f[2].v; rp.dx = f[3].v; rp.dy = f[4].v; rp.dz = f[5].v;
    rp.tmin = f[6].v; rp.tmax = f[7].v; rp.time = f[8].v;
    return rp;
}

/* Closest hit of the rays of paths [0, count): hits t, prim, b1, b2 */
__kernel void pwf_trace(MLT_KARGS_pwf_trace)
{
    uint first = get_global_id(0) * MLT_PACKET_SIZE;
    if (first >= count) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    uint n = cap, cnt = min(count - first, MLT_PACKET_SIZE);
    RayPacket rp = pwf_packet(state, 0, WF_S_O, WF_S_D, WF_S_TMIN, WF_S_TMAX, WF_S_TIME, first, cnt, n);
    HitPacket h = bvh_intersect_packet(&sc, &rp, cnt == MLT_PACKET_SIZE ? MLT_PACKET_ALL : (1u << cnt) - 1u, 0);
    MltLanes16F t, b1, b2; MltLanes16U p;
    t.v = h.t; b1.v = h.b1; b2.v = h.b2; p.v = h.prim;
    for (uint l = 0u; l < cnt; ++l) {
        size_t r = first + l;
        hits[(size_t)WF_H_T * n + r] = t.s[l]; hits[(size_t)WF_H_PRIM * n + r] = as_float(p.s[l]);
        hits[(size_t)WF_H_B1 * n + r] = b1.s[l]; hits[(size_t)WF_H_B2 * n + r] = b2.s[l];
    }
}

/* path_li's loop body at vertex `depth` for paths [0, count) */
__kernel void pwf_shade(MLT_KARGS_pwf_shade)
{
    uint i = get_global_id(0);
    if (i >= count) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    wf_shade_scalar(&sc, state, hits, shadow, alive, i, cap, depth, rng_key(seed, MLT_RNG_PATH), max_depth, rr_depth);
}

/* Blocks of WF_BLOCK paths (work-item b: paths [b WF_BLOCK, (b + 1) WF_BLOCK) of [0, count)):
 * the block's live paths and shadow rays at blocks[2 b], blocks[2 b + 1] */
__kernel void pwf_count(MLT_KARGS_pwf_count)
{
    uint b = get_global_id(0), first = b * WF_BLOCK;
    if (first >= count) return;
    uint n = cap, end = min(count, first + WF_BLOCK), nl = 0u, ns = 0u;
    __global const float* sh = shadow;
    for (uint i = first; i < end; ++i) {
        nl += alive[i] != 0u;
        ns += WF_SH(WF_SH_VALID) != 0.0f;
    }
    blocks[2u * b] = nl; blocks[2u * b + 1u] = ns;
}

/* One work-item: blocks' counts to their first places in the next queue and the shadow
 * queue (exclusive prefix sums, block order); the totals at counters[0], counters[1] */
__kernel void pwf_scan(MLT_KARGS_pwf_scan)
{
    if (get_global_id(0) != 0u) return;
    uint nl = 0u, ns = 0u;
    for (uint b = 0u; b < n_blocks; ++b) {
        uint l = blocks[2u * b], s = blocks[2u * b + 1u];
        blocks[2u * b] = nl; blocks[2u * b + 1u] = ns;
        nl += l; ns += s;
    }
    counters[0] = nl; counters[1] = ns;
}

/* Block b's paths in order (as pwf_count): a live path i gets the next place j of the next
 * queue (src[j] = i, dst[i] = j), an ended one's radiance goes to its place in `radiance`
 * (dst[i]), a shadow ray gets the next place j of the shadow queue (shadow_src[j] = i).
 * Queue order is path order, so the next vertex's packets hold neighbouring paths. */
__kernel void pwf_lists(MLT_KARGS_pwf_lists)
{
    uint b = get_global_id(0), first = b * WF_BLOCK;
    if (first >= count) return;
    uint n = cap, end = min(count, first + WF_BLOCK);
    uint dl = blocks[2u * b], ds = blocks[2u * b + 1u];
    __global const float* st = state;
    __global const float* sh = shadow;
    for (uint i = first; i < end; ++i) {
        if (alive[i]) {
            src[dl] = i; dst[i] = dl; ++dl;
        } else {
            uint slot = (as_uint(WF_ST(WF_S_SAMPLE)) - sample_base) * pixel_count + (as_uint(WF_ST(WF_S_PIXEL)) - pixel_base);
            dst[i] = slot;
            radiance[3u * (size_t)slot] = WF_ST(WF_S_L);
            radiance[3u * (size_t)slot + 1u] = WF_ST(WF_S_L + 1);
            radiance[3u * (size_t)slot + 2u] = WF_ST(WF_S_L + 2);
        }
        if (WF_SH(WF_SH_VALID) != 0.0f) shadow_src[ds++] = i;
    }
}

/* Next-queue place j of [0, counters[0]): the state of path src[j] (a gather: the stores
 * are contiguous) */
__kernel void pwf_gather(MLT_KARGS_pwf_gather)
{
    uint j = get_global_id(0);
    if (j >= count || j >= counters[0]) return;
    size_t n = cap, i = src[j];
#pragma unroll
    for (uint w = 0u; w < WF_STATE_WORDS; ++w) next_state[w * n + j] = state[w * n + i];
}

/* Any hit of the shadow rays of paths shadow_src[0 .. count) (tmin 0); where unoccluded,
 * L += a * c at the path's place dst[i] (wf_connect's expression): its next-queue state
 * where it lives on, else its radiance */
__kernel void pwf_shadow(MLT_KARGS_pwf_shadow)
{
    uint first = get_global_id(0) * MLT_PACKET_SIZE;
    if (first >= count) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    uint n = cap, cnt = min(count - first, MLT_PACKET_SIZE);
    __global const float* sh = shadow;
    RayPacket rp = pwf_packet(sh, shadow_src, WF_SH_O, WF_SH_D, NULL_INDEX, WF_SH_TMAX, WF_SH_TIME, first, cnt, n);
    HitPacket h = bvh_intersect_packet(&sc, &rp, cnt == MLT_PACKET_SIZE ? MLT_PACKET_ALL : (1u << cnt) - 1u, 1);
    MltLanes16U p;
    p.v = h.prim;
    for (uint l = 0u; l < cnt; ++l) {
        if (p.s[l] != NULL_INDEX) continue;
        uint i = shadow_src[first + l], to = dst[i];
        float c = WF_SH(WF_SH_C);
        if (alive[i]) {
            next_state[(size_t)WF_S_L * n + to] += WF_SH(WF_SH_A) * c;
            next_state[(size_t)(WF_S_L + 1) * n + to] += WF_SH(WF_SH_A + 1) * c;
            next_state[(size_t)(WF_S_L + 2) * n + to] += WF_SH(WF_SH_A + 2) * c;
        } else {
            radiance[3u * (size_t)to] += WF_SH(WF_SH_A) * c;
            radiance[3u * (size_t)to + 1u] += WF_SH(WF_SH_A + 1) * c;
            radiance[3u * (size_t)to + 2u] += WF_SH(WF_SH_A + 2) * c;
        }
    }
}

/* path_trace_pixel's box-filter sums of the launch: pixel lid's finite samples in sample
 * order (rgb, count) at out_sum[4 lid ..], the non-finite ones counted */
__kernel MLT_KERNEL_HINT void pwf_accumulate(MLT_KARGS_pwf_accumulate)
{
    uint lid = get_global_id(0);
    if (lid >= pixel_count) return;
    float3 sum = (float3)(0.0f);
    uint m = 0u, bad = 0u;
    for (uint k = 0u; k < spp; ++k) {
        float3 L = vload3((size_t)k * pixel_count + lid, radiance);
        if (is_finite3(L)) { sum += L; ++m; } else ++bad;
    }
    vstore4((float4)(sum, (float)m), lid, out_sum);
    if (bad) atomic_add(n_nonfinite, bad);
}
