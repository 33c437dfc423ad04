/* Surface interaction at a ray hit: position, normals, uv, material, light. */
#ifndef MLT_SURFACE_H
#define MLT_SURFACE_H

typedef struct {
    float3 p;      /* world position */
    float3 ng;     /* geometric normal (winding / outward for spheres, after flip_normals) */
    float3 ns;     /* shading normal */
    float2 uv;
    uint material, light, prim;
    Frame frame;   /* shading frame around ns */
} Surface;

MLT_INLINE Surface surface_at(const SceneData* sc, const Ray* r, const Hit* h)
{
    Surface s;
    s.prim = h->prim;
    if (h->prim < sc->n_tris) {
        uint tri = h->prim;
        __global const TriInfo* ti = &sc->tri_info[tri];
        uint i0 = sc->tri_vidx[3 * tri], i1 = sc->tri_vidx[3 * tri + 1], i2 = sc->tri_vidx[3 * tri + 2];
        float3 p0, p1, p2;
        tri_vertices(sc, tri, r->time, &p0, &p1, &p2);
        float b1 = h->b1, b2 = h->b2, b0 = 1.0f - b1 - b2;
        s.p = b0 * p0 + b1 * p1 + b2 * p2;
        s.ng = mlt_normalize(mlt_cross(p1 - p0, p2 - p0));
        s.ns = tri_shading_normal(sc, tri, b1, b2, s.ng);
        s.uv = (float2)(b1, b2);
        if (ti->flags & MLT_TRI_HAS_UV)
            s.uv = b0 * vload2(i0, sc->uvs) + b1 * vload2(i1, sc->uvs) + b2 * vload2(i2, sc->uvs);
        s.material = ti->material;
        s.light = ti->light;
    } else {
        __global const Sphere* sp = &sc->spheres[h->prim - sc->n_tris];
        float3 c = sphere_center(sp, r->time);
        float3 p = r->o + r->d * h->t;
        float3 n = mlt_normalize(p - c);
        s.p = c + n * sp->radius;          /* reproject onto the surface */
        s.ng = (sp->flags & MLT_SPHERE_FLIP) ? -n : n;
        s.ns = s.ng;
        /* Mitsuba's sphere uv: (phi / 2pi, theta / pi) in the sphere's local frame */
        float phi = atan2(n.y, n.x);
        if (phi < 0.0f) phi += 2.0f * MLT_PI;
        s.uv = (float2)(phi * MLT_INV_2PI, acos(clamp(n.z, -1.0f, 1.0f)) * MLT_INV_PI);
        s.material = sp->material;
        s.light = sp->light;
    }
    s.frame = frame_from_normal(s.ns);
    return s;
}

#endif
