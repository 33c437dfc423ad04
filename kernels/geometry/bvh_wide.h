/* Wide BVH traversal (-D MLT_BVH_WIDTH 4 or 8): one ray against all children of a node with
 * one float4 / float8 slab test (Embree-style single-ray SIMD, which PoCL's CPU compiler
 * turns into SSE / AVX inside one work-item), children visited near to far from a fixed
 * stack of (node, entry distance) pairs, leaves of TriBlocks tested MLT_TRI_BLOCK triangles
 * at a time (float4, watertight). Tree layout: mltcl/accel/wide.py. */
#ifndef MLT_BVH_WIDE_H
#define MLT_BVH_WIDE_H

/* PoCL 3.0 calls its vloadn / any / fmin / fmax builtins out of line (perf shows them as
 * functions of their own, ~15% of the path tracer), so the hot loops below use aligned
 * vector loads through pointer casts (node rows are 16 / 32-byte aligned: sizeof is a
 * multiple of 32 for BvhNode8 and of 16 for BvhNode4 and TriBlock, and buffers are aligned
 * to at least 128 bytes), component-wise ?: for min / max (no NaN can occur: inverse
 * directions are finite) and unions to read lanes. */
#if MLT_BVH_WIDTH == 8
typedef float8 MltWFloat;
typedef int8 MltWInt;
MLT_INLINE int mlt_any_w(int8 m) { int4 a = m.lo | m.hi; int2 b = a.lo | a.hi; return (b.x | b.y) < 0; }
#else
typedef float4 MltWFloat;
typedef int4 MltWInt;
MLT_INLINE int mlt_any_w(int4 m) { int2 b = m.lo | m.hi; return (b.x | b.y) < 0; }
#endif
MLT_INLINE int mlt_any4(int4 m) { int2 b = m.lo | m.hi; return (b.x | b.y) < 0; }
#define MLT_WROW(p, row) (((__global const MltWFloat*)(p))[row])
#define MLT_ROW4(p, row) (((__global const float4*)(p))[row])
#define MLT_VMIN(a, b) ((a) < (b) ? (a) : (b))
#define MLT_VMAX(a, b) ((a) > (b) ? (a) : (b))
/* bit i of lane i, to turn a lane mask into a bit mask (mlt_or_lanes) */
#if MLT_BVH_WIDTH == 8
#define MLT_LANE_BITS ((int8)(1, 2, 4, 8, 16, 32, 64, 128))
#define mlt_or_lanes(s) ((s)[0] | (s)[1] | (s)[2] | (s)[3] | (s)[4] | (s)[5] | (s)[6] | (s)[7])
#else
#define MLT_LANE_BITS ((int4)(1, 2, 4, 8))
#define mlt_or_lanes(s) ((s)[0] | (s)[1] | (s)[2] | (s)[3])
#endif
typedef union { float4 v; float s[4]; } MltLanes4;
typedef union { MltWFloat v; float s[MLT_BVH_WIDTH]; } MltLanesWF;
typedef union { MltWInt v; int s[MLT_BVH_WIDTH]; } MltLanesWI;

#if MLT_TRI_BLOCK != 4
#error "TriBlock lanes are tested as float4"
#endif

/* Per-ray constants of the watertight ray/triangle test (Woop, Benthin and Wald 2013,
 * "Watertight Ray/Triangle Intersection", JCGT 2(1)): kz is the axis where |d| is largest,
 * kx, ky the other two (swapped for a negative d[kz] to keep the winding), o permuted, and
 * the shear that maps d to (0, 0, 1). */
typedef struct {
    uint kx, ky, kz;
    float sx, sy, sz;
    float ox, oy, oz;
} RayShear;

MLT_INLINE float comp3(float3 v, uint k) { return k == 0u ? v.x : (k == 1u ? v.y : v.z); }

MLT_INLINE RayShear ray_shear(const Ray* r)
{
    RayShear s;
    float3 ad = fabs(r->d);
    uint kz = ad.x > ad.y ? (ad.x > ad.z ? 0u : 2u) : (ad.y > ad.z ? 1u : 2u);
    uint kx = kz == 2u ? 0u : kz + 1u;
    uint ky = kx == 2u ? 0u : kx + 1u;
    float dz = comp3(r->d, kz);
    if (dz < 0.0f) { uint t = kx; kx = ky; ky = t; }
    s.kx = kx; s.ky = ky; s.kz = kz;
    float4 q = (float4)(comp3(r->d, kx), comp3(r->d, ky), 1.0f, 1.0f) / (float4)(dz);   /* one division */
    s.sx = q.x; s.sy = q.y; s.sz = q.z;
    s.ox = comp3(r->o, kx); s.oy = comp3(r->o, ky); s.oz = comp3(r->o, kz);
    return s;
}

/* One vertex coordinate row of a block, at the ray's time for moving blocks. The lerp is
 * written out so that a lane whose two positions are equal keeps its position exactly. */
MLT_INLINE float4 block_row(const SceneData* sc, __global const TriBlock* b, uint bi, uint row, float time, int moving)
{
    float4 v = MLT_ROW4(b->v, row);
#if MLT_HAS_MOTION
    if (moving) v = v + (MLT_ROW4(sc->blocks1[bi].v, row) - v) * (float4)(time);
#endif
    return v;
}

/* Closest hit of r among the primitives of block bi nearer than h->t (h updated). The edge
 * functions of a shared edge are computed from the same exact numbers in both triangles,
 * with FMA contraction off, so a ray through an edge or a vertex never slips between them.
 * Only the lanes flagged as triangles count (empty and sphere lanes hold zeros). */
MLT_HOT_INLINE void block_intersect(const SceneData* sc, uint bi, const Ray* r, const RayShear* k, Hit* h)
{
#pragma OPENCL FP_CONTRACT OFF
    __global const TriBlock* b = &sc->blocks[bi];
    uint flags = b->flags;
    int moving = (flags & MLT_BLOCK_MOVING) != 0u;
    float4 ox = (float4)(k->ox), oy = (float4)(k->oy), oz = (float4)(k->oz);
    float4 sx = (float4)(k->sx), sy = (float4)(k->sy), sz = (float4)(k->sz);
    float4 az = block_row(sc, b, bi, k->kz, r->time, moving) - oz;
    float4 bz = block_row(sc, b, bi, 3u + k->kz, r->time, moving) - oz;
    float4 cz = block_row(sc, b, bi, 6u + k->kz, r->time, moving) - oz;
    float4 ax = block_row(sc, b, bi, k->kx, r->time, moving) - ox - sx * az;
    float4 ay = block_row(sc, b, bi, k->ky, r->time, moving) - oy - sy * az;
    float4 bx = block_row(sc, b, bi, 3u + k->kx, r->time, moving) - ox - sx * bz;
    float4 by = block_row(sc, b, bi, 3u + k->ky, r->time, moving) - oy - sy * bz;
    float4 cx = block_row(sc, b, bi, 6u + k->kx, r->time, moving) - ox - sx * cz;
    float4 cy = block_row(sc, b, bi, 6u + k->ky, r->time, moving) - oy - sy * cz;
    float4 u = cx * by - cy * bx;
    float4 v = ax * cy - ay * cx;
    float4 w = bx * ay - by * ax;
    float4 zero = (float4)(0.0f);
    /* inside: u, v, w all >= 0 or all <= 0 (as min / max: Oclgrind 21.10 mis-evaluates the
     * equivalent chain of or-ed vector comparisons, (u < 0) | (v < 0) | (w < 0)) */
    float4 lo = MLT_VMIN(u, MLT_VMIN(v, w)), hi = MLT_VMAX(u, MLT_VMAX(v, w));
    float4 det = u + v + w;
    float4 tt = (u * az + v * bz + w * cz) * sz;   /* t * det */
    /* t = tt / det in (tmin, h->t), compared without dividing: flip signs for det < 0 */
    int4 dneg = det < zero;
    float4 adet = dneg ? -det : det;
    float4 stt = dneg ? -tt : tt;
    int4 lane = (((int4)((int)flags) >> (int4)(MLT_BLOCK_TRI_SHIFT, MLT_BLOCK_TRI_SHIFT + 1,
                                                MLT_BLOCK_TRI_SHIFT + 2, MLT_BLOCK_TRI_SHIFT + 3)) & (int4)(1)) != (int4)(0);
    int4 ok = lane & ((lo >= zero) | (hi <= zero)) & (det != zero) & (adet < (float4)(INFINITY))
            & (stt > (float4)(r->tmin) * adet) & (stt < (float4)(h->t) * adet);
    if (mlt_any4(ok)) {
        float4 inv = 1.0f / det;
        MltLanes4 tl, ul, vl;
        tl.v = ok ? tt * inv : (float4)(MLT_INF);
        ul.v = v * inv; vl.v = w * inv;
        /* the first lane of the smallest t (no t is NaN: ok lanes have tt != 0, det finite), as
         * updating h lane by lane on t < h->t would pick it, without a branch per lane */
        uint k = tl.s[1] < tl.s[0] ? 1u : 0u;
        k = tl.s[2] < tl.s[k] ? 2u : k;
        k = tl.s[3] < tl.s[k] ? 3u : k;
        if (tl.s[k] < h->t) { h->t = tl.s[k]; h->prim = b->prim[k]; h->b1 = ul.s[k]; h->b2 = vl.s[k]; }
    }
    uint sph = flags & ((1u << MLT_TRI_BLOCK) - 1u);
    if (sph) {
        for (uint i = 0u; i < 4u; ++i) {
            if (!(sph & (1u << i))) continue;
            uint p = b->prim[i];
            __global const Sphere* s = &sc->spheres[p - sc->n_tris];
            float ts = sphere_intersect(r->o, r->d, sphere_center(s, r->time), s->radius, r->tmin, h->t);
            if (ts >= 0.0f && ts < h->t) { h->t = ts; h->prim = p; h->b1 = 0.0f; h->b2 = 0.0f; }
        }
    }
}

/* Closest hit along r within (tmin, tmax). any_hit != 0: stop at the first hit (shadow rays). */
MLT_INLINE Hit bvh_intersect(const SceneData* sc, const Ray* r, int any_hit)
{
    Hit h; h.t = r->tmax; h.prim = NULL_INDEX; h.b1 = 0.0f; h.b2 = 0.0f;
    if (sc->n_tris + sc->n_spheres == 0u) return h;
    float3 inv_d = safe_inv_dir(r->d);
    RayShear shear = ray_shear(r);
    /* rows of the near and far planes per axis (bounds rows: min_x, max_x, min_y, max_y,
     * min_z, max_z): the near plane is the min for a positive direction. Empty child slots
     * have inverted boxes, which this test always rejects. */
    uint rnx = inv_d.x < 0.0f ? 1u : 0u, rny = inv_d.y < 0.0f ? 3u : 2u, rnz = inv_d.z < 0.0f ? 5u : 4u;
    uint rfx = 1u - rnx, rfy = 5u - rny, rfz = 9u - rnz;
    MltWFloat ox = (MltWFloat)(r->o.x), oy = (MltWFloat)(r->o.y), oz = (MltWFloat)(r->o.z);
    MltWFloat ix = (MltWFloat)(inv_d.x), iy = (MltWFloat)(inv_d.y), iz = (MltWFloat)(inv_d.z);
    uint st_node[MLT_BVH_STACK];
    float st_t[MLT_BVH_STACK];
    int sp = 0;
    uint cur = 0u;
    for (;;) {
        __global const float* bb = sc->nodes[cur].bounds;
        MltWFloat tnx = (MLT_WROW(bb, rnx) - ox) * ix, tfx = (MLT_WROW(bb, rfx) - ox) * ix;
        MltWFloat tny = (MLT_WROW(bb, rny) - oy) * iy, tfy = (MLT_WROW(bb, rfy) - oy) * iy;
        MltWFloat tnz = (MLT_WROW(bb, rnz) - oz) * iz, tfz = (MLT_WROW(bb, rfz) - oz) * iz;
        MltWFloat tn = MLT_VMAX(MLT_VMAX(tnx, tny), MLT_VMAX(tnz, (MltWFloat)(0.0f)));
        MltWFloat tf = MLT_VMIN(MLT_VMIN(tfx, tfy), MLT_VMIN(tfz, (MltWFloat)(h.t)));
        /* 1 + 2 ulp slack keeps axis-aligned slabs from being missed at grazing angles */
        MltWInt hit = tn <= tf * 1.00000024f;
        if (mlt_any_w(hit)) {
            MltLanesWF dist;
            MltLanesWI hm;
            dist.v = tn;
            hm.v = hit & MLT_LANE_BITS;
            uint mask = (uint)mlt_or_lanes(hm.s);
            __global const uint* ch = sc->nodes[cur].child;
            /* push the hit children in slot order, keeping this node's run sorted far
             * (bottom) to near (top); an any-hit ray (its answer is whether something is hit,
             * not what) keeps slot order */
            int base = sp;
            if (any_hit) {
                for (; mask != 0u && sp < MLT_BVH_STACK; mask &= mask - 1u) {
                    uint i = mlt_ctz(mask);
                    st_node[sp] = ch[i]; st_t[sp] = dist.s[i]; ++sp;
                }
            }
            for (; mask != 0u && sp < MLT_BVH_STACK; mask &= mask - 1u) {
                uint i = mlt_ctz(mask);
                float d = dist.s[i];
                int j = sp++;
                while (j > base && st_t[j - 1] < d) { st_node[j] = st_node[j - 1]; st_t[j] = st_t[j - 1]; --j; }
                st_node[j] = ch[i]; st_t[j] = d;
            }
        }
        /* pop nearest first, skipping entries beyond the closest hit; leaves are tested here */
        cur = NULL_INDEX;
        while (sp > 0) {
            --sp;
            if (st_t[sp] > h.t) continue;
            uint c = st_node[sp];
            if (!(c & MLT_BVH_LEAF_BIT)) { cur = c; break; }
            uint first = c & MLT_BVH_BLOCK_MASK, nb = ((c >> MLT_BVH_LEAF_SHIFT) & (MLT_BVH_LEAF_MAXB - 1u)) + 1u;
            for (uint k = 0u; k < nb; ++k) block_intersect(sc, first + k, r, &shear, &h);
            if (any_hit && h.prim != NULL_INDEX) return h;
        }
        if (cur == NULL_INDEX) return h;
    }
}

#endif
