#ifndef MLT_TRIANGLE_H
#define MLT_TRIANGLE_H

/* Vertex positions of triangle tri at normalised time: unindexed, in BVH leaf order (the
 * host permutes triangles so a leaf's triangles sit next to each other in memory). */
MLT_INLINE void tri_vertices(const SceneData* sc, uint tri, float time, float3* p0, float3* p1, float3* p2)
{
    __global const float* q = sc->pos0 + 9u * tri;
    *p0 = load3(q, 0); *p1 = load3(q, 1); *p2 = load3(q, 2);
#if MLT_HAS_MOTION
    if (sc->tri_info[tri].flags & MLT_PRIM_MOVING) {
        __global const float* q1 = sc->pos1 + 9u * tri;
        *p0 = mix(*p0, load3(q1, 0), time);
        *p1 = mix(*p1, load3(q1, 1), time);
        *p2 = mix(*p2, load3(q1, 2), time);
    }
#endif
}

/* Interpolated vertex normal at barycentrics (b1, b2) of triangle tri, or ng when the mesh
 * has no normals (or they cancel). */
MLT_INLINE float3 tri_shading_normal(const SceneData* sc, uint tri, float b1, float b2, float3 ng)
{
    if (!(sc->tri_info[tri].flags & MLT_TRI_HAS_NORMALS)) return ng;
    uint i0 = sc->tri_vidx[3 * tri], i1 = sc->tri_vidx[3 * tri + 1], i2 = sc->tri_vidx[3 * tri + 2];
    float3 n = (1.0f - b1 - b2) * load3(sc->normals, i0) + b1 * load3(sc->normals, i1) + b2 * load3(sc->normals, i2);
    float len = mlt_length(n);
    return len > 0.0f ? n / len : ng;
}

/* Moller-Trumbore; returns t in (tmin, tmax) or -1. */
MLT_INLINE float tri_intersect(float3 o, float3 d, float3 p0, float3 p1, float3 p2,
                               float tmin, float tmax, float* b1, float* b2)
{
    float3 e1 = p1 - p0, e2 = p2 - p0;
    float3 pv = mlt_cross(d, e2);
    float det = mlt_dot(e1, pv);
    if (det == 0.0f || !mlt_isfinite(det)) return -1.0f;
    float inv = 1.0f / det;
    float3 tv = o - p0;
    float u = mlt_dot(tv, pv) * inv;
    if (u < 0.0f || u > 1.0f) return -1.0f;
    float3 qv = mlt_cross(tv, e1);
    float v = mlt_dot(d, qv) * inv;
    if (v < 0.0f || u + v > 1.0f) return -1.0f;
    float t = mlt_dot(e2, qv) * inv;
    if (!(t > tmin && t < tmax)) return -1.0f;
    *b1 = u; *b2 = v;
    return t;
}

#endif
