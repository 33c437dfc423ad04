#ifndef MLT_TRIANGLE_H
#define MLT_TRIANGLE_H

MLT_INLINE float3 tri_vertex(const SceneData* sc, uint v, uint flags, float time)
{
    float3 p = vload3(v, sc->pos0);
    if (flags & MLT_PRIM_MOVING) p = mix(p, vload3(v, sc->pos1), time);
    return p;
}

MLT_INLINE void tri_vertices(const SceneData* sc, uint tri, float time, float3* p0, float3* p1, float3* p2)
{
    uint flags = sc->tri_info[tri].flags;
    *p0 = tri_vertex(sc, sc->tri_vidx[3 * tri + 0], flags, time);
    *p1 = tri_vertex(sc, sc->tri_vidx[3 * tri + 1], flags, time);
    *p2 = tri_vertex(sc, sc->tri_vidx[3 * tri + 2], flags, time);
}

/* Moller-Trumbore; returns t in (tmin, tmax) or -1. */
MLT_INLINE float tri_intersect(float3 o, float3 d, float3 p0, float3 p1, float3 p2,
                               float tmin, float tmax, float* b1, float* b2)
{
    float3 e1 = p1 - p0, e2 = p2 - p0;
    float3 pv = cross(d, e2);
    float det = dot(e1, pv);
    if (det == 0.0f || !isfinite(det)) return -1.0f;
    float inv = 1.0f / det;
    float3 tv = o - p0;
    float u = dot(tv, pv) * inv;
    if (u < 0.0f || u > 1.0f) return -1.0f;
    float3 qv = cross(tv, e1);
    float v = dot(d, qv) * inv;
    if (v < 0.0f || u + v > 1.0f) return -1.0f;
    float t = dot(e2, qv) * inv;
    if (!(t > tmin && t < tmax)) return -1.0f;
    *b1 = u; *b2 = v;
    return t;
}

#endif
