/* Wide BVH traversal (-D MLT_BVH_WIDTH 4 or 8): one ray against all children of a node with
 * one float4 / float8 slab test (Embree-style single-ray SIMD, which PoCL's CPU compiler
 * turns into SSE / AVX inside one work-item), children visited near to far from a fixed
 * stack of (node, entry distance) pairs, leaves of TriBlocks tested MLT_TRI_BLOCK triangles
 * at a time (float4 Moller-Trumbore). Tree layout: mltcl/accel/wide.py. */
#ifndef MLT_BVH_WIDE_H
#define MLT_BVH_WIDE_H

#if MLT_BVH_WIDTH == 8
typedef float8 MltWFloat;
typedef int8 MltWInt;
#define MLT_WLOAD vload8
#define MLT_WSTORE vstore8
#else
typedef float4 MltWFloat;
typedef int4 MltWInt;
#define MLT_WLOAD vload4
#define MLT_WSTORE vstore4
#endif

#if MLT_TRI_BLOCK != 4
#error "TriBlock lanes are tested as float4"
#endif

/* Closest (or, with h->prim set on return, any) hit of r among the primitives of block bi,
 * nearer than h->t. Empty lanes and sphere lanes have zero edges, so det == 0 rejects them. */
MLT_INLINE void block_intersect(const SceneData* sc, uint bi, const Ray* r, Hit* h)
{
    __global const TriBlock* b = &sc->blocks[bi];
    float4 v0x = vload4(0, b->v0x), v0y = vload4(0, b->v0y), v0z = vload4(0, b->v0z);
    float4 e1x = vload4(0, b->e1x), e1y = vload4(0, b->e1y), e1z = vload4(0, b->e1z);
    float4 e2x = vload4(0, b->e2x), e2y = vload4(0, b->e2y), e2z = vload4(0, b->e2z);
    uint flags = b->flags;
#if MLT_HAS_MOTION
    if (flags & MLT_BLOCK_MOVING) {
        __global const TriBlock* b1 = &sc->blocks1[bi];
        float4 tt = (float4)(r->time);
        v0x = mix(v0x, vload4(0, b1->v0x), tt); v0y = mix(v0y, vload4(0, b1->v0y), tt);
        v0z = mix(v0z, vload4(0, b1->v0z), tt);
        e1x = mix(e1x, vload4(0, b1->e1x), tt); e1y = mix(e1y, vload4(0, b1->e1y), tt);
        e1z = mix(e1z, vload4(0, b1->e1z), tt);
        e2x = mix(e2x, vload4(0, b1->e2x), tt); e2y = mix(e2y, vload4(0, b1->e2y), tt);
        e2z = mix(e2z, vload4(0, b1->e2z), tt);
    }
#endif
    float4 dx = (float4)(r->d.x), dy = (float4)(r->d.y), dz = (float4)(r->d.z);
    /* pv = d x e2, det = e1 . pv */
    float4 pvx = dy * e2z - dz * e2y, pvy = dz * e2x - dx * e2z, pvz = dx * e2y - dy * e2x;
    float4 det = e1x * pvx + e1y * pvy + e1z * pvz;
    float4 inv = 1.0f / det;
    float4 tvx = (float4)(r->o.x) - v0x, tvy = (float4)(r->o.y) - v0y, tvz = (float4)(r->o.z) - v0z;
    float4 u = (tvx * pvx + tvy * pvy + tvz * pvz) * inv;
    /* qv = tv x e1 */
    float4 qvx = tvy * e1z - tvz * e1y, qvy = tvz * e1x - tvx * e1z, qvz = tvx * e1y - tvy * e1x;
    float4 v = (dx * qvx + dy * qvy + dz * qvz) * inv;
    float4 t = (e2x * qvx + e2y * qvy + e2z * qvz) * inv;
    int4 ok = (det != (float4)(0.0f)) & isfinite(det) & (u >= (float4)(0.0f)) & (u <= (float4)(1.0f))
            & (v >= (float4)(0.0f)) & (u + v <= (float4)(1.0f))
            & (t > (float4)(r->tmin)) & (t < (float4)(h->t));
    if (any(ok)) {
        float tl[4], ul[4], vl[4];
        vstore4(select((float4)(MLT_INF), t, ok), 0, tl);
        vstore4(u, 0, ul); vstore4(v, 0, vl);
        for (uint i = 0u; i < 4u; ++i) {
            if (tl[i] < h->t) { h->t = tl[i]; h->prim = b->prim[i]; h->b1 = ul[i]; h->b2 = vl[i]; }
        }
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
        MltWFloat tnx = (MLT_WLOAD(rnx, bb) - ox) * ix, tfx = (MLT_WLOAD(rfx, bb) - ox) * ix;
        MltWFloat tny = (MLT_WLOAD(rny, bb) - oy) * iy, tfy = (MLT_WLOAD(rfy, bb) - oy) * iy;
        MltWFloat tnz = (MLT_WLOAD(rnz, bb) - oz) * iz, tfz = (MLT_WLOAD(rfz, bb) - oz) * iz;
        MltWFloat tn = fmax(fmax(tnx, tny), fmax(tnz, (MltWFloat)(0.0f)));
        MltWFloat tf = fmin(fmin(tfx, tfy), fmin(tfz, (MltWFloat)(h.t)));
        /* 1 + 2 ulp slack keeps axis-aligned slabs from being missed at grazing angles */
        MltWInt hit = tn <= tf * 1.00000024f;
        if (any(hit)) {
            float dist[MLT_BVH_WIDTH];
            int hm[MLT_BVH_WIDTH];
            MLT_WSTORE(tn, 0, dist);
            MLT_WSTORE(hit, 0, hm);
            __global const uint* ch = sc->nodes[cur].child;
            /* push the hit children, keeping this node's run sorted far (bottom) to near (top) */
            int base = sp;
            for (int i = 0; i < MLT_BVH_WIDTH; ++i) {
                if (!hm[i] || sp >= MLT_BVH_STACK) continue;
                float d = dist[i];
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
            for (uint k = 0u; k < nb; ++k) block_intersect(sc, first + k, r, &h);
            if (any_hit && h.prim != NULL_INDEX) return h;
        }
        if (cur == NULL_INDEX) return h;
    }
}

#endif
