/* Emitters seen from the light side (BDPT light subpaths, light tracing): sampling an
 * emitted ray, and the densities of a given light vertex and emitted direction.
 *
 * A light vertex is the emitter's surface point p with its emitting normal n_e (the
 * geometric normal turned to the side the shading normal emits from), or, for an infinite
 * emitter, a direction: such rays start on a disk of the world's bounding sphere (centre,
 * radius world.w) facing the scene, as pbrt does (a directional light's all along its one
 * direction: a delta in direction, whose "density" is the pmf alone). Densities:
 *   pdf_pos: per area of p, the light-selection pmf included (point and spot lights: the
 *            pmf, a delta in position; infinite lights: 1 / (pi R^2) of the disk)
 *   pdf_dir: per solid angle of the emitted direction (area lights: cosine about n_e;
 *            point lights: uniform sphere; spots: uniform in the cutoff cone; infinite lights: the envmap's own direction
 *            density, pmf included, as infinite_eval returns it).
 * Densities from NEE (light_sample, scene/lights.h) are not these: spheres are sampled by
 * their cone there. */
#ifndef MLT_EMISSION_H
#define MLT_EMISSION_H

typedef struct {
    float3 p, n_e;      /* origin and emitting normal (infinite lights: n_e = d) */
    float3 d;           /* unit emitted direction */
    float3 Le;          /* radiance along d (point lights: intensity) */
    float pdf_pos, pdf_dir;
    uint light;
    int delta_pos, infinite;
} EmissionSample;

/* The direction a point light emits along (uniform over the sphere), or a spot (uniform
 * over its cutoff cone, as Mitsuba 3's spot), and its solid-angle density. */
MLT_INLINE float3 point_light_sample_dir(__global const Light* l, float2 u)
{
    if (l->type != MLT_LIGHT_SPOT) return sample_uniform_sphere(u);
    float cos_t = 1.0f - u.x * (1.0f - cos(l->cutoff));
    float sin_t = safe_sqrt(1.0f - cos_t * cos_t);
    float2 sc = mlt_sincos_2pi(u.y);
    return light_to_world(l, (float3)(sin_t * sc.y, sin_t * sc.x, cos_t));
}

MLT_INLINE float point_light_pdf_dir(__global const Light* l, float3 d)
{
    if (l->type != MLT_LIGHT_SPOT) return pdf_uniform_sphere_w();
    float cos_t = l->to_local[6] * d.x + l->to_local[7] * d.y + l->to_local[8] * d.z;
    float cos_max = cos(l->cutoff);
    return cos_t > cos_max ? 1.0f / (2.0f * MLT_PI * (1.0f - cos_max)) : 0.0f;
}

/* Area of emitting primitive li at normalised time (triangles move; spheres keep radius). */
MLT_INLINE float light_area(const SceneData* sc, uint li, float time)
{
    __global const Light* l = &sc->lights[li];
    if (l->type != MLT_LIGHT_TRIANGLE) return l->area;
    float3 p0, p1, p2;
    tri_vertices(sc, l->prim, time, &p0, &p1, &p2);
    return 0.5f * mlt_length(mlt_cross(p1 - p0, p2 - p0));
}

/* Is emitter li at infinity (constant, envmap, directional: its vertices are directions)? */
MLT_INLINE int light_is_infinite(const SceneData* sc, uint li)
{
    uint t = sc->lights[li].type;
    return t == MLT_LIGHT_CONSTANT || t == MLT_LIGHT_ENVMAP || t == MLT_LIGHT_DIRECTIONAL;
}

MLT_INLINE EmissionSample light_sample_emission(const SceneData* sc, float time, float4 world,
                                                float u_sel, float2 u_pos, float2 u_dir)
{
    EmissionSample es;
    es.p = (float3)(0.0f); es.n_e = (float3)(0.0f, 0.0f, 1.0f); es.d = es.n_e; es.Le = (float3)(0.0f);
    es.pdf_pos = 0.0f; es.pdf_dir = 0.0f; es.light = NULL_INDEX; es.delta_pos = 0; es.infinite = 0;
    float pmf;
    uint li = light_pick(sc, u_sel, &pmf);
    if (li == NULL_INDEX) return es;
    __global const Light* l = &sc->lights[li];
    es.light = li;
    if (light_is_point(l->type)) {
        es.p = garr3(l->pos);
        es.d = point_light_sample_dir(l, u_dir);
        es.n_e = es.d;
        es.Le = point_intensity(l, es.d);
        es.pdf_pos = pmf;
        es.pdf_dir = point_light_pdf_dir(l, es.d);
        es.delta_pos = 1;
        return es;
    }
    if (light_is_infinite(sc, li)) {
        /* a direction toward the emitter, then a point on the disk facing it */
        float3 to_env = l->type == MLT_LIGHT_CONSTANT ? sample_uniform_sphere(u_dir)
                      : l->type == MLT_LIGHT_DIRECTIONAL ? directional_to_light(l) : env_sample_dir(sc, l, u_dir);
        float pdf_w;
        es.Le = infinite_eval(sc, li, to_env, &pdf_w);
        Frame fr = frame_from_normal(to_env);
        float2 q = sample_disk_concentric(u_pos) * world.w;
        es.p = world.xyz + to_env * world.w + fr.s * q.x + fr.t * q.y;
        es.d = -to_env;
        es.n_e = es.d;
        es.pdf_pos = 1.0f / (MLT_PI * world.w * world.w);
        es.pdf_dir = pdf_w;
        es.infinite = 1;
        if (!(pdf_w > 0.0f)) es.Le = (float3)(0.0f);
        return es;
    }
    float3 ng, ns;
    if (l->type == MLT_LIGHT_TRIANGLE) {
        float3 p0, p1, p2;
        tri_vertices(sc, l->prim, time, &p0, &p1, &p2);
        float2 b = sample_triangle_bary(u_pos);
        es.p = (1.0f - b.x - b.y) * p0 + b.x * p1 + b.y * p2;
        ng = mlt_normalize(mlt_cross(p1 - p0, p2 - p0));
        ns = tri_shading_normal(sc, l->prim, b.x, b.y, ng);
    } else {
        __global const Sphere* s = &sc->spheres[l->prim - sc->n_tris];
        float3 n = sample_uniform_sphere(u_pos);
        es.p = sphere_center(s, time) + n * s->radius;
        ng = (s->flags & MLT_SPHERE_FLIP) ? -n : n;
        ns = ng;
    }
    es.n_e = emitting_normal(ng, ns);
    float3 dl = sample_cosine_hemisphere(u_dir);
    Frame fr = frame_from_normal(es.n_e);
    es.d = mlt_normalize(frame_to_world(&fr, dl));
    es.Le = area_emitted(sc, li, ns, es.d);
    es.pdf_pos = pmf / light_area(sc, li, time);
    es.pdf_dir = pdf_cosine_hemisphere_w(dl);
    return es;
}

/* pdf_pos of a light vertex: area light li at any of its points, or the infinite light
 * along direction to_env (pmf x its direction density: pbrt's InfiniteLightDensity). */
MLT_INLINE float light_pdf_origin(const SceneData* sc, uint li, float3 to_env, float time)
{
    if (light_is_infinite(sc, li)) {
        float pdf_w;
        infinite_eval(sc, li, to_env, &pdf_w);
        return pdf_w;
    }
    if (light_is_point(sc->lights[li].type)) return light_pmf(sc, li);
    return light_pmf(sc, li) / light_area(sc, li, time);
}

/* pdf_dir of emitting direction d (unit, away from the light) at a light vertex with
 * emitting normal n_e (infinite lights: the disk's positional density instead, per area
 * perpendicular to d). */
MLT_INLINE float light_pdf_dir(const SceneData* sc, uint li, float3 n_e, float3 d, float4 world)
{
    uint t = sc->lights[li].type;
    if (light_is_point(t)) return point_light_pdf_dir(&sc->lights[li], d);
    if (light_is_infinite(sc, li)) return 1.0f / (MLT_PI * world.w * world.w);
    return mlt_fmax(mlt_dot(n_e, d), 0.0f) * MLT_INV_PI;
}

#endif
