/* Packet traversal of the 8-wide BVH: 16 rays per work-item in float16 / int16 lanes with an
 * active mask (AVX-512's width), over the same BvhNode8 tree and TriBlock leaves as
 * geometry/bvh_wide.h (layout: mltcl/accel/wide.py). A node is visited once for all the
 * packet's rays that reach it: each child box is tested against the 16 rays at once and
 * pushed with the mask of the rays that hit it; a leaf tests each of its triangles against
 * those rays in float16 with the per-lane arithmetic of block_intersect (the same watertight
 * test, FMA contraction off, the block's lanes chosen first-smallest), spheres lane by lane
 * with sphere_intersect, moving blocks lerped per lane at each ray's time. Each ray's hit
 * is therefore the single-ray kernel's up to the order in which leaves are reached (which of
 * two primitives hit at the same t is reported; which occluder an any-hit ray reports).
 *
 * Build options
 *   MLT_PACKET_ORDER  1 (default): children pushed near to far by the entry distance of the
 *                     packet's first active ray; 0: slot order. Any-hit queries use slot order.
 *   MLT_PACKET_SPARSE k > 0 (default 4): a stack entry reached by at most k rays is finished
 *                     ray by ray (single-ray traversal of that subtree, bvh_subtree_single);
 *                     0: never (docs/benchmarks.md "Packet traversal" has the measurements).
 *   MLT_PACKET_CULL   1: a stack entry keeps each ray's entry distance, and a ray whose hit is
 *                     nearer by the time the entry is popped drops out of it; 0 (default): the
 *                     entry's rays all go on (the next node's box test drops them).
 *   MLT_PACKET_PORTABLE_MASK 1: lane masks to bits by or-reduction even where portable.h has
 *                     MLT_MASK16_BITS (AVX-512's vpmovd2m). */
#ifndef MLT_BVH_PACKET_H
#define MLT_BVH_PACKET_H

#if MLT_BVH_WIDTH != 8
#error "packet traversal reads the 8-wide tree (-D MLT_BVH_WIDTH 8)"
#endif
#ifndef MLT_PACKET_ORDER
#define MLT_PACKET_ORDER 1
#endif
#ifndef MLT_PACKET_SPARSE
#define MLT_PACKET_SPARSE 4
#endif
#ifndef MLT_PACKET_CULL
#define MLT_PACKET_CULL 0
#endif
#ifndef MLT_PACKET_PORTABLE_MASK
#define MLT_PACKET_PORTABLE_MASK 0
#endif

#define MLT_PACKET_SIZE 16u
#define MLT_PACKET_ALL 0xFFFFu
typedef union { float16 v; float s[16]; } MltLanes16F;
typedef union { int16 v; int s[16]; } MltLanes16I;
typedef union { uint16 v; uint s[16]; } MltLanes16U;
/* bit i of lane i, to turn a lane mask into a bit mask and back */
#define MLT_LANE_BITS16 ((int16)(1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768))

MLT_INLINE uint mlt_bits16(int16 m)
{
#if defined(MLT_MASK16_BITS) && !MLT_PACKET_PORTABLE_MASK
    return MLT_MASK16_BITS(m);
#else
    int16 b = m & MLT_LANE_BITS16;
    int8 c = b.lo | b.hi;
    int4 d = c.lo | c.hi;
    int2 e = d.lo | d.hi;
    return (uint)(e.x | e.y);
#endif
}
MLT_INLINE int16 mlt_mask16(uint bits) { return ((int16)((int)bits) & MLT_LANE_BITS16) != (int16)(0); }
/* lane-wise choice among three by an axis index 0, 1, 2 */
#define MLT_SEL3(k, x, y, z) ((k) == (int16)(0) ? (x) : ((k) == (int16)(1) ? (y) : (z)))

/* 16 rays, lane l = ray l */
typedef struct {
    float16 ox, oy, oz, dx, dy, dz, tmin, tmax, time;
} RayPacket;

/* 16 hits: t (tmax where prim is NULL_INDEX), prim, barycentrics b1, b2 */
typedef struct {
    float16 t, b1, b2;
    uint16 prim;
} HitPacket;

/* ray_shear of each lane, kept as lane masks of the axis indices */
typedef struct {
    int16 kx, ky, kz;
    float16 sx, sy, sz, ox, oy, oz;
} PacketShear;

MLT_INLINE PacketShear packet_shear(const RayPacket* r)
{
    PacketShear s;
    float16 ax = as_float16(as_int16(r->dx) & (int16)(0x7FFFFFFF));
    float16 ay = as_float16(as_int16(r->dy) & (int16)(0x7FFFFFFF));
    float16 az = as_float16(as_int16(r->dz) & (int16)(0x7FFFFFFF));
    int16 kz = ax > ay ? (ax > az ? (int16)(0) : (int16)(2)) : (ay > az ? (int16)(1) : (int16)(2));
    int16 kx = kz == (int16)(2) ? (int16)(0) : kz + (int16)(1);
    int16 ky = kx == (int16)(2) ? (int16)(0) : kx + (int16)(1);
    float16 dz = MLT_SEL3(kz, r->dx, r->dy, r->dz);
    int16 flip = dz < (float16)(0.0f);
    int16 t = kx;
    kx = flip ? ky : kx;
    ky = flip ? t : ky;
    s.kx = kx; s.ky = ky; s.kz = kz;
    s.sx = MLT_SEL3(kx, r->dx, r->dy, r->dz) / dz;
    s.sy = MLT_SEL3(ky, r->dx, r->dy, r->dz) / dz;
    s.sz = (float16)(1.0f) / dz;
    s.ox = MLT_SEL3(kx, r->ox, r->oy, r->oz);
    s.oy = MLT_SEL3(ky, r->ox, r->oy, r->oz);
    s.oz = MLT_SEL3(kz, r->ox, r->oy, r->oz);
    return s;
}

/* One ray of the packet, as the single-ray code takes it */
MLT_INLINE Ray packet_lane_ray(const RayPacket* rp, uint l)
{
    MltLanes16F ox, oy, oz, dx, dy, dz, t0, t1, tm;
    ox.v = rp->ox; oy.v = rp->oy; oz.v = rp->oz; dx.v = rp->dx; dy.v = rp->dy; dz.v = rp->dz;
    t0.v = rp->tmin; t1.v = rp->tmax; tm.v = rp->time;
    Ray r;
    r.o = (float3)(ox.s[l], oy.s[l], oz.s[l]); r.d = (float3)(dx.s[l], dy.s[l], dz.s[l]);
    r.tmin = t0.s[l]; r.tmax = t1.s[l]; r.time = tm.s[l];
    return r;
}

/* A moving vertex coordinate at each lane's time: block_row's lerp, outside packet_block's
 * FP_CONTRACT OFF like block_row, so that it contracts (or not) the same way. */
MLT_INLINE float16 packet_lerp(float16 v0, float v1, float16 time) { return v0 + ((float16)(v1) - v0) * time; }

/* Closest hits of the rays in act among the primitives of block bi nearer than h->t (h
 * updated): block_intersect's arithmetic lane by lane, triangle after triangle. */
MLT_HOT_INLINE void packet_block(const SceneData* sc, uint bi, const RayPacket* r, const PacketShear* k,
                                 int16 act, HitPacket* h)
{
#pragma OPENCL FP_CONTRACT OFF
    __global const TriBlock* b = &sc->blocks[bi];
    uint flags = b->flags;
    float16 zero = (float16)(0.0f);
    float16 ht0 = h->t;
    float16 bt = (float16)(MLT_INF), bu = zero, bv = zero;
    uint16 bp = h->prim;
    int16 found = (int16)(0);
    for (uint j = 0u; j < MLT_TRI_BLOCK; ++j) {
        if (!(flags & (1u << (MLT_BLOCK_TRI_SHIFT + j)))) continue;
        __global const float* v = b->v + j;
        float16 p[9];
        for (uint q = 0u; q < 9u; ++q) p[q] = (float16)(v[4u * q]);
#if MLT_HAS_MOTION
        if (flags & MLT_BLOCK_MOVING) {
            __global const float* v1 = sc->blocks1[bi].v + j;
            for (uint q = 0u; q < 9u; ++q) p[q] = packet_lerp(p[q], v1[4u * q], r->time);
        }
#endif
        float16 az = MLT_SEL3(k->kz, p[0], p[1], p[2]) - k->oz;
        float16 bz = MLT_SEL3(k->kz, p[3], p[4], p[5]) - k->oz;
        float16 cz = MLT_SEL3(k->kz, p[6], p[7], p[8]) - k->oz;
        float16 ax = MLT_SEL3(k->kx, p[0], p[1], p[2]) - k->ox - k->sx * az;
        float16 ay = MLT_SEL3(k->ky, p[0], p[1], p[2]) - k->oy - k->sy * az;
        float16 bx = MLT_SEL3(k->kx, p[3], p[4], p[5]) - k->ox - k->sx * bz;
        float16 by = MLT_SEL3(k->ky, p[3], p[4], p[5]) - k->oy - k->sy * bz;
        float16 cx = MLT_SEL3(k->kx, p[6], p[7], p[8]) - k->ox - k->sx * cz;
        float16 cy = MLT_SEL3(k->ky, p[6], p[7], p[8]) - k->oy - k->sy * cz;
        float16 u = cx * by - cy * bx;
        float16 vv = ax * cy - ay * cx;
        float16 w = bx * ay - by * ax;
        float16 lo = MLT_VMIN(u, MLT_VMIN(vv, w)), hi = MLT_VMAX(u, MLT_VMAX(vv, w));
        float16 det = u + vv + w;
        float16 tt = (u * az + vv * bz + w * cz) * k->sz;
        int16 dneg = det < zero;
        float16 adet = dneg ? -det : det;
        float16 stt = dneg ? -tt : tt;
        int16 ok = act & ((lo >= zero) | (hi <= zero)) & (det != zero) & (adet < (float16)(INFINITY))
                 & (stt > r->tmin * adet) & (stt < ht0 * adet);
        if (mlt_bits16(ok)) {
            float16 inv = 1.0f / det;
            float16 t = tt * inv;
            int16 better = ok & (t < bt);   /* the first lane of the smallest t, as block_intersect picks */
            bt = better ? t : bt;
            bu = better ? vv * inv : bu;
            bv = better ? w * inv : bv;
            bp = better ? (uint16)(b->prim[j]) : bp;
            found |= better;
        }
    }
    int16 upd = found & (bt < ht0);
    h->t = upd ? bt : h->t;
    h->b1 = upd ? bu : h->b1;
    h->b2 = upd ? bv : h->b2;
    h->prim = upd ? bp : h->prim;
    uint sph = flags & ((1u << MLT_TRI_BLOCK) - 1u);
    uint lanes = mlt_bits16(act);
    if (sph && lanes) {
        MltLanes16F ht, hb1, hb2;
        MltLanes16U hp;
        ht.v = h->t; hb1.v = h->b1; hb2.v = h->b2; hp.v = h->prim;
        for (; lanes != 0u; lanes &= lanes - 1u) {
            uint l = mlt_ctz(lanes);
            Ray rl = packet_lane_ray(r, l);
            for (uint i = 0u; i < MLT_TRI_BLOCK; ++i) {
                if (!(sph & (1u << i))) continue;
                uint pi = b->prim[i];
                __global const Sphere* s = &sc->spheres[pi - sc->n_tris];
                float ts = sphere_intersect(rl.o, rl.d, sphere_center(s, rl.time), s->radius, rl.tmin, ht.s[l]);
                if (ts >= 0.0f && ts < ht.s[l]) { ht.s[l] = ts; hp.s[l] = pi; hb1.s[l] = 0.0f; hb2.s[l] = 0.0f; }
            }
        }
        h->t = ht.v; h->b1 = hb1.v; h->b2 = hb2.v; h->prim = hp.v;
    }
}

#if MLT_PACKET_SPARSE
/* bvh_intersect of one ray from node c (an inner node or a leaf child code) on, with the hit
 * h found so far: the packet's stack entry finished by a ray alone. */
MLT_INLINE void bvh_subtree_single(const SceneData* sc, uint c, const Ray* r, Hit* h, int any_hit)
{
    float3 inv_d = safe_inv_dir(r->d);
    RayShear shear = ray_shear(r);
    uint rnx = inv_d.x < 0.0f ? 1u : 0u, rny = inv_d.y < 0.0f ? 3u : 2u, rnz = inv_d.z < 0.0f ? 5u : 4u;
    uint rfx = 1u - rnx, rfy = 5u - rny, rfz = 9u - rnz;
    MltWFloat ox = (MltWFloat)(r->o.x), oy = (MltWFloat)(r->o.y), oz = (MltWFloat)(r->o.z);
    MltWFloat ix = (MltWFloat)(inv_d.x), iy = (MltWFloat)(inv_d.y), iz = (MltWFloat)(inv_d.z);
    uint st_node[MLT_BVH_STACK];
    float st_t[MLT_BVH_STACK];
    int sp = 0;
    st_node[sp] = c; st_t[sp] = 0.0f; ++sp;
    while (sp > 0) {
        --sp;
        if (st_t[sp] > h->t) continue;
        uint cur = st_node[sp];
        if (cur & MLT_BVH_LEAF_BIT) {
            uint first = cur & MLT_BVH_BLOCK_MASK, nb = ((cur >> MLT_BVH_LEAF_SHIFT) & (MLT_BVH_LEAF_MAXB - 1u)) + 1u;
            for (uint k = 0u; k < nb; ++k) block_intersect(sc, first + k, r, &shear, h);
            if (any_hit && h->prim != NULL_INDEX) return;
            continue;
        }
        __global const float* bb = sc->nodes[cur].bounds;
        MltWFloat tnx = (MLT_WROW(bb, rnx) - ox) * ix, tfx = (MLT_WROW(bb, rfx) - ox) * ix;
        MltWFloat tny = (MLT_WROW(bb, rny) - oy) * iy, tfy = (MLT_WROW(bb, rfy) - oy) * iy;
        MltWFloat tnz = (MLT_WROW(bb, rnz) - oz) * iz, tfz = (MLT_WROW(bb, rfz) - oz) * iz;
        MltWFloat tn = MLT_VMAX(MLT_VMAX(tnx, tny), MLT_VMAX(tnz, (MltWFloat)(0.0f)));
        MltWFloat tf = MLT_VMIN(MLT_VMIN(tfx, tfy), MLT_VMIN(tfz, (MltWFloat)(h->t)));
        MltWInt hit = tn <= tf * 1.00000024f;
        if (!mlt_any_w(hit)) continue;
        MltLanesWF dist;
        MltLanesWI hm;
        dist.v = tn;
        hm.v = hit & MLT_LANE_BITS;
        uint mask = (uint)mlt_or_lanes(hm.s);
        __global const uint* ch = sc->nodes[cur].child;
        int base = sp;
        for (; mask != 0u && sp < MLT_BVH_STACK; mask &= mask - 1u) {
            uint i = mlt_ctz(mask);
            float d = dist.s[i];
            int j = sp++;
            while (!any_hit && j > base && st_t[j - 1] < d) { st_node[j] = st_node[j - 1]; st_t[j] = st_t[j - 1]; --j; }
            st_node[j] = ch[i]; st_t[j] = d;
        }
    }
}
#endif

/* Closest hits of the rays in lanes `active` (bit l: lane l) within (tmin, tmax);
 * any_hit != 0: each ray stops at its first hit. Lanes outside active come back as misses. */
MLT_INLINE HitPacket bvh_intersect_packet(const SceneData* sc, const RayPacket* r, uint active, int any_hit)
{
    HitPacket h;
    h.t = r->tmax; h.b1 = (float16)(0.0f); h.b2 = (float16)(0.0f); h.prim = (uint16)(NULL_INDEX);
    if (sc->n_tris + sc->n_spheres == 0u || active == 0u) return h;
    PacketShear shear = packet_shear(r);
    float16 q = (float16)(1.0f);
    float16 ix = r->dx != (float16)(0.0f) ? q / r->dx : (float16)(1e30f);
    float16 iy = r->dy != (float16)(0.0f) ? q / r->dy : (float16)(1e30f);
    float16 iz = r->dz != (float16)(0.0f) ? q / r->dz : (float16)(1e30f);
    int16 nx = ix < (float16)(0.0f), ny = iy < (float16)(0.0f), nz = iz < (float16)(0.0f);
    uint st_node[MLT_BVH_STACK];
    uint st_mask[MLT_BVH_STACK];
#if MLT_PACKET_ORDER
    float st_t[MLT_BVH_STACK];
#endif
#if MLT_PACKET_CULL
    float16 st_tn[MLT_BVH_STACK];
#endif
    int sp = 0;
    uint cur = 0u, cur_mask = active, done = 0u;
    for (;;) {
        /* the children of node cur against the rays in cur_mask */
        __global const float* bb = sc->nodes[cur].bounds;
        __global const uint* ch = sc->nodes[cur].child;
        int16 act = mlt_mask16(cur_mask);
#if MLT_PACKET_ORDER
        uint lead = mlt_ctz(cur_mask);
        int base = sp;
#endif
        for (uint i = 0u; i < 8u; ++i) {
            uint c = ch[i];
            if (c == NULL_INDEX) continue;
            float lx = bb[i], hx = bb[8u + i], ly = bb[16u + i], hy = bb[24u + i], lz = bb[32u + i], hz = bb[40u + i];
            float16 tnx = ((nx ? (float16)(hx) : (float16)(lx)) - r->ox) * ix;
            float16 tfx = ((nx ? (float16)(lx) : (float16)(hx)) - r->ox) * ix;
            float16 tny = ((ny ? (float16)(hy) : (float16)(ly)) - r->oy) * iy;
            float16 tfy = ((ny ? (float16)(ly) : (float16)(hy)) - r->oy) * iy;
            float16 tnz = ((nz ? (float16)(hz) : (float16)(lz)) - r->oz) * iz;
            float16 tfz = ((nz ? (float16)(lz) : (float16)(hz)) - r->oz) * iz;
            float16 tn = MLT_VMAX(MLT_VMAX(tnx, tny), MLT_VMAX(tnz, (float16)(0.0f)));
            float16 tf = MLT_VMIN(MLT_VMIN(tfx, tfy), MLT_VMIN(tfz, h.t));
            /* 1 + 2 ulp slack, as bvh_wide.h */
            uint m = mlt_bits16(act & (tn <= tf * 1.00000024f));
            if (m == 0u || sp >= MLT_BVH_STACK) continue;
#if MLT_PACKET_ORDER
            /* near to far by the lead ray's entry (rays that miss: last) */
            MltLanes16F tl;
            tl.v = tn;
            float d = (m >> lead) & 1u ? tl.s[lead] : INFINITY;
            int j = sp++;
            while (!any_hit && j > base && st_t[j - 1] < d) {
                st_node[j] = st_node[j - 1]; st_mask[j] = st_mask[j - 1]; st_t[j] = st_t[j - 1];
#if MLT_PACKET_CULL
                st_tn[j] = st_tn[j - 1];
#endif
                --j;
            }
            st_node[j] = c; st_mask[j] = m; st_t[j] = d;
#else
            int j = sp++;
            st_node[j] = c; st_mask[j] = m;
#endif
#if MLT_PACKET_CULL
            st_tn[j] = tn;
#endif
        }
        /* pop; leaves are tested here */
        cur = NULL_INDEX;
        while (sp > 0) {
            --sp;
            uint c = st_node[sp];
            uint m = st_mask[sp] & ~done;
#if MLT_PACKET_CULL
            if (!any_hit) m &= mlt_bits16(st_tn[sp] <= h.t);
#endif
            if (m == 0u) continue;
#if MLT_PACKET_SPARSE
            if (popcount(m) <= MLT_PACKET_SPARSE) {
                MltLanes16F ht, hb1, hb2;
                MltLanes16U hp;
                ht.v = h.t; hb1.v = h.b1; hb2.v = h.b2; hp.v = h.prim;
                for (uint mm = m; mm != 0u; mm &= mm - 1u) {
                    uint l = mlt_ctz(mm);
                    Ray rl = packet_lane_ray(r, l);
                    Hit hl; hl.t = ht.s[l]; hl.prim = hp.s[l]; hl.b1 = hb1.s[l]; hl.b2 = hb2.s[l];
                    bvh_subtree_single(sc, c, &rl, &hl, any_hit);
                    ht.s[l] = hl.t; hp.s[l] = hl.prim; hb1.s[l] = hl.b1; hb2.s[l] = hl.b2;
                }
                h.t = ht.v; h.b1 = hb1.v; h.b2 = hb2.v; h.prim = hp.v;
                if (any_hit) {
                    done |= mlt_bits16(h.prim != (uint16)(NULL_INDEX));
                    if ((done & active) == active) return h;
                }
                continue;
            }
#endif
            if (!(c & MLT_BVH_LEAF_BIT)) { cur = c; cur_mask = m; break; }
            uint first = c & MLT_BVH_BLOCK_MASK, nb = ((c >> MLT_BVH_LEAF_SHIFT) & (MLT_BVH_LEAF_MAXB - 1u)) + 1u;
            int16 act_leaf = mlt_mask16(m);
            for (uint k = 0u; k < nb; ++k) packet_block(sc, first + k, r, &shear, act_leaf, &h);
            if (any_hit) {
                done |= mlt_bits16(h.prim != (uint16)(NULL_INDEX));
                if ((done & active) == active) return h;
            }
        }
        if (cur == NULL_INDEX) return h;
    }
}

#endif
