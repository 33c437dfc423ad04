/* Surface interaction at a ray hit: position, normals, uv, material, light. */
#ifndef MLT_SURFACE_H
#define MLT_SURFACE_H

#include "scene/texture.h"

typedef struct {
    float3 p;      /* world position */
    float3 ng;     /* geometric normal (winding / outward for spheres, after flip_normals) */
    float3 ns;     /* shading normal */
    float2 uv;
    uint material, light, prim;
    Frame frame;   /* shading frame around ns */
} Surface;

/* Mitsuba's normalmap and bumpmap on the material at s (Material.tex_normal): the shading
 * normal from the texture, in the frame of ns with its tangent along dp/du (normalmap,
 * flags & MLT_MAT_NORMALMAP: n = 2 rgb - 1), or from the bumped surface derivatives
 * dp/du + ns (scale dh/du - ns.dp/du), dp/dv alike, facing ng (bumpmap, scale = bump_scale). */
MLT_INLINE void surface_perturb_normal(const SceneData* sc, Surface* s, float3 dpdu, float3 dpdv)
{
    __global const Material* m = &sc->materials[s->material];
    float3 n = s->ns, np;
    if (m->flags & MLT_MAT_NORMALMAP) {
        float3 ts = dpdu - n * mlt_dot(n, dpdu);
        float l2 = mlt_dot(ts, ts);
        ts = l2 > 0.0f ? ts * mlt_rsqrt(l2) : frame_from_normal(n).s;
        float3 c = tex_eval(sc, m->tex_normal, s->uv) * 2.0f - (float3)(1.0f);
        np = ts * c.x + mlt_cross(n, ts) * c.y + n * c.z;
    } else {
        float2 g = m->bump_scale * tex_grad(sc, m->tex_normal, s->uv);
        float3 du = dpdu + n * (g.x - mlt_dot(n, dpdu)), dv = dpdv + n * (g.y - mlt_dot(n, dpdv));
        np = mlt_cross(du, dv);
        if (mlt_dot(np, s->ng) < 0.0f) np = -np;
    }
    float l2 = mlt_dot(np, np);
    if (l2 > 0.0f && mlt_isfinite(l2)) s->ns = np * mlt_rsqrt(l2);
}

MLT_SHADING_INLINE Surface surface_at(const SceneData* sc, const Ray* r, const Hit* h)
{
    Surface s;
    float3 dpdu = (float3)(0.0f), dpdv = (float3)(0.0f);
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
        if (sc->materials[s.material].tex_normal != NULL_INDEX) {
            /* dp/du, dp/dv from the uvs (Mitsuba's mesh: a frame about ng without them) */
            float2 t0 = (float2)(0.0f), t1 = (float2)(1.0f, 0.0f), t2 = (float2)(0.0f, 1.0f);
            if (ti->flags & MLT_TRI_HAS_UV) { t0 = vload2(i0, sc->uvs); t1 = vload2(i1, sc->uvs); t2 = vload2(i2, sc->uvs); }
            float2 d1 = t1 - t0, d2 = t2 - t0;
            float det = d1.x * d2.y - d1.y * d2.x;
            if (det != 0.0f && (ti->flags & MLT_TRI_HAS_UV)) {
                dpdu = (d2.y * (p1 - p0) - d1.y * (p2 - p0)) / det;
                dpdv = (d1.x * (p2 - p0) - d2.x * (p1 - p0)) / det;
            } else {
                Frame f = frame_from_normal(s.ng);
                dpdu = f.s; dpdv = f.t;
            }
        }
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
        /* Mitsuba's sphere: dp/du = 2 pi r (-n.y, n.x, 0), dp/dv = pi r (n.z cos phi, n.z sin phi, -sin theta) */
        float st = mlt_sqrt(mlt_fmax(n.x * n.x + n.y * n.y, 0.0f));
        dpdu = (2.0f * MLT_PI * sp->radius) * (float3)(-n.y, n.x, 0.0f);
        dpdv = st > 0.0f ? (MLT_PI * sp->radius) * (float3)(n.z * n.x / st, n.z * n.y / st, -st) : (float3)(0.0f);
    }
    if (sc->materials[s.material].tex_normal != NULL_INDEX) surface_perturb_normal(sc, &s, dpdu, dpdv);
    s.frame = frame_from_normal(s.ns);
    return s;
}

#endif
