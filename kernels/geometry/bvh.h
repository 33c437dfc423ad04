/* BVH traversal with a fixed-size stack (no recursion). -D MLT_BVH_WIDTH=2: the binary tree
 * below (node layout: mltcl/accel/bvh.py); 4 or 8: the wide tree of geometry/bvh_wide.h. */
#ifndef MLT_BVH_H
#define MLT_BVH_H

/* 1 / d per axis (1e30 where d is 0): one vector division, the same IEEE quotients as three
 * scalar ones. */
MLT_INLINE float3 safe_inv_dir(float3 d)
{
    float3 q = (float3)(1.0f) / d;
    return d != (float3)(0.0f) ? q : (float3)(1e30f);
}

#if MLT_BVH_WIDTH != 2
#include "geometry/bvh_wide.h"
#else

MLT_INLINE float bvh_box_hit(__global const BvhNode* n, float3 o, float3 inv_d, float tmax)
{
    float3 t0 = (garr3(n->bmin) - o) * inv_d;
    float3 t1 = (garr3(n->bmax) - o) * inv_d;
    float3 tn = fmin(t0, t1), tf = fmax(t0, t1);
    float enter = mlt_fmax(mlt_fmax(tn.x, tn.y), mlt_fmax(tn.z, 0.0f));
    float leave = mlt_fmin(mlt_fmin(tf.x, tf.y), mlt_fmin(tf.z, tmax));
    /* 1 + 2 ulp slack keeps axis-aligned slabs from being missed at grazing angles */
    return enter <= leave * 1.00000024f ? enter : MLT_INF;
}

MLT_INLINE float prim_intersect(const SceneData* sc, uint p, const Ray* r, float tmax, float* b1, float* b2)
{
    if (p < sc->n_tris) {
        float3 p0, p1, p2;
        tri_vertices(sc, p, r->time, &p0, &p1, &p2);
        return tri_intersect(r->o, r->d, p0, p1, p2, r->tmin, tmax, b1, b2);
    }
    __global const Sphere* s = &sc->spheres[p - sc->n_tris];
    return sphere_intersect(r->o, r->d, sphere_center(s, r->time), s->radius, r->tmin, tmax);
}

/* Closest hit along r within (tmin, tmax). any_hit != 0: stop at the first hit (shadow rays). */
MLT_INLINE Hit bvh_intersect(const SceneData* sc, const Ray* r, int any_hit)
{
    Hit h; h.t = r->tmax; h.prim = NULL_INDEX; h.b1 = 0.0f; h.b2 = 0.0f;
    if (sc->n_tris + sc->n_spheres == 0u) return h;   /* empty scene: the root box means nothing */
    float3 inv_d = safe_inv_dir(r->d);
    uint stack[MLT_BVH_STACK];
    int sp = 0;
    if (bvh_box_hit(&sc->nodes[0], r->o, inv_d, h.t) == MLT_INF) return h;
    uint node = 0u;
    for (;;) {
        __global const BvhNode* n = &sc->nodes[node];
        if (n->count > 0u) {
            for (uint i = 0; i < n->count; ++i) {
                uint p = sc->prim_index[n->left_first + i];
                float b1 = 0.0f, b2 = 0.0f;
                float t = prim_intersect(sc, p, r, h.t, &b1, &b2);
                if (t >= 0.0f && t < h.t) {
                    h.t = t; h.prim = p; h.b1 = b1; h.b2 = b2;
                    if (any_hit) return h;
                }
            }
        } else {
            uint c0 = n->left_first, c1 = c0 + 1u;
            float d0 = bvh_box_hit(&sc->nodes[c0], r->o, inv_d, h.t);
            float d1 = bvh_box_hit(&sc->nodes[c1], r->o, inv_d, h.t);
            if (d0 != MLT_INF && d1 != MLT_INF) {
                uint near_c = d0 <= d1 ? c0 : c1, far_c = d0 <= d1 ? c1 : c0;
                if (sp < MLT_BVH_STACK) stack[sp++] = far_c;
                node = near_c;
                continue;
            }
            if (d0 != MLT_INF) { node = c0; continue; }
            if (d1 != MLT_INF) { node = c1; continue; }
        }
        /* pop, skipping nodes now farther than the closest hit */
        for (;;) {
            if (sp == 0) return h;
            node = stack[--sp];
            if (bvh_box_hit(&sc->nodes[node], r->o, inv_d, h.t) != MLT_INF) break;
        }
    }
}

#endif /* MLT_BVH_WIDTH */

#endif
