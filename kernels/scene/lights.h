/* Emitters: area lights on triangles and spheres (one-sided, emitting along the shading
 * normal, as Mitsuba's `area`), point lights, and one infinite light (constant or envmap).
 * Light selection: light_cdf over Light entries (one per emitting triangle/sphere), built on
 * the host in proportion to emitted power. */
#ifndef MLT_LIGHTS_H
#define MLT_LIGHTS_H

#define MLT_LIGHT_TRIANGLE 0u
#define MLT_LIGHT_SPHERE   1u
#define MLT_LIGHT_POINT    2u
#define MLT_LIGHT_CONSTANT 3u
#define MLT_LIGHT_ENVMAP   4u

typedef struct {
    float3 Li;       /* radiance (or intensity / d^2 for point lights) arriving at the shading point */
    float3 dir;      /* unit direction from the shading point toward the light */
    float dist;      /* distance to the light sample (MLT_INF for infinite lights) */
    float pdf_w;     /* selection pmf x solid-angle density (delta lights: pmf only) */
    int delta;
} LightSample;

MLT_INLINE float light_pmf(const SceneData* sc, uint li) { return sc->light_cdf[li + 1] - sc->light_cdf[li]; }

MLT_INLINE float3 light_to_local(__global const Light* l, float3 d)
{
    return (float3)(l->to_local[0] * d.x + l->to_local[1] * d.y + l->to_local[2] * d.z,
                    l->to_local[3] * d.x + l->to_local[4] * d.y + l->to_local[5] * d.z,
                    l->to_local[6] * d.x + l->to_local[7] * d.y + l->to_local[8] * d.z);
}
MLT_INLINE float3 light_to_world(__global const Light* l, float3 d)   /* transpose: rotation */
{
    return (float3)(l->to_local[0] * d.x + l->to_local[3] * d.y + l->to_local[6] * d.z,
                    l->to_local[1] * d.x + l->to_local[4] * d.y + l->to_local[7] * d.z,
                    l->to_local[2] * d.x + l->to_local[5] * d.y + l->to_local[8] * d.z);
}

/* ---------------------------------------------------------------- envmap (lat-long)
 * Mitsuba 3: local direction v -> uv = (atan2(v.x, -v.z) / 2pi, acos(v.y) / pi).
 * env_data[env_cdf ...]: marginal cdf (h + 1), conditional cdfs (h rows of w + 1), then
 * the piecewise-constant density over the uv square per texel (h * w). Radiance is looked
 * up per texel (nearest), so evaluation and sampling describe the same function. */
MLT_INLINE uint env_texel(__global const Light* l, float3 v_local, float* sin_theta)
{
    float u = atan2(v_local.x, -v_local.z) * MLT_INV_2PI;
    u -= floor(u);
    float cos_t = clamp(v_local.y, -1.0f, 1.0f);
    float v = acos(cos_t) * MLT_INV_PI;
    *sin_theta = safe_sqrt(1.0f - cos_t * cos_t);
    uint ix = min((uint)(u * (float)l->env_w), l->env_w - 1u);
    uint iy = min((uint)(v * (float)l->env_h), l->env_h - 1u);
    return iy * l->env_w + ix;
}

MLT_INLINE float3 infinite_eval(const SceneData* sc, uint li, float3 d_world, float* pdf_w)
{
    __global const Light* l = &sc->lights[li];
    float pmf = light_pmf(sc, li);
    if (l->type == MLT_LIGHT_CONSTANT) {
        *pdf_w = pmf * MLT_INV_4PI;
        return garr3(l->radiance);
    }
    float sin_t;
    uint t = env_texel(l, light_to_local(l, d_world), &sin_t);
    __global const float* pdf_uv = sc->env_data + l->env_cdf + (l->env_h + 1u) + l->env_h * (l->env_w + 1u);
    *pdf_w = sin_t > 0.0f ? pmf * pdf_uv[t] / (2.0f * MLT_PI * MLT_PI * sin_t) : 0.0f;
    return vload3(t, sc->texels + l->env_tex) * l->scale;
}

MLT_INLINE float3 env_sample_dir(const SceneData* sc, __global const Light* l, float2 u, float* pdf_uv_out)
{
    __global const float* marg = sc->env_data + l->env_cdf;
    uint iy = sample_cdf(marg, l->env_h, u.y);
    float ry = (u.y - marg[iy]) / fmax(marg[iy + 1] - marg[iy], 1e-30f);
    __global const float* cond = marg + (l->env_h + 1u) + iy * (l->env_w + 1u);
    uint ix = sample_cdf(cond, l->env_w, u.x);
    float rx = (u.x - cond[ix]) / fmax(cond[ix + 1] - cond[ix], 1e-30f);
    float uu = ((float)ix + clamp(rx, 0.0f, 0.99999994f)) / (float)l->env_w;
    float vv = ((float)iy + clamp(ry, 0.0f, 0.99999994f)) / (float)l->env_h;
    float phi = uu * 2.0f * MLT_PI, theta = vv * MLT_PI;
    float st = sin(theta);
    *pdf_uv_out = st;
    return light_to_world(l, (float3)(sin(phi) * st, cos(theta), -cos(phi) * st));
}

/* ---------------------------------------------------------------- area lights */
MLT_INLINE float3 area_emitted(const SceneData* sc, uint li, float3 ns, float3 w_out)
{
    return dot(ns, w_out) > 0.0f ? garr3(sc->lights[li].radiance) : (float3)(0.0f);
}

/* Solid-angle density of reaching surface point (p_l, n_l) of light li from p by light sampling. */
MLT_INLINE float area_pdf_w(const SceneData* sc, uint li, float3 p, float3 p_l, float3 n_l, float time)
{
    __global const Light* l = &sc->lights[li];
    float area = l->area;
    if (l->type == MLT_LIGHT_TRIANGLE) {
        float3 p0, p1, p2;
        tri_vertices(sc, l->prim, time, &p0, &p1, &p2);
        area = 0.5f * length(cross(p1 - p0, p2 - p0));
    }
    float3 d = p_l - p;
    float d2 = dot(d, d);
    float cos_l = fabs(dot(n_l, d)) / sqrt(d2);
    if (cos_l <= 0.0f || area <= 0.0f) return 0.0f;
    return light_pmf(sc, li) * d2 / (area * cos_l);
}

/* Sample a light for shading point p at normalised time. u_sel picks the light, u a point. */
MLT_INLINE LightSample light_sample(const SceneData* sc, float3 p, float time, float u_sel, float2 u)
{
    LightSample ls;
    ls.Li = (float3)(0.0f); ls.pdf_w = 0.0f; ls.delta = 0; ls.dist = MLT_INF; ls.dir = (float3)(0.0f, 0.0f, 1.0f);
    if (sc->n_lights == 0u) return ls;
    uint li = sample_cdf(sc->light_cdf, sc->n_lights, u_sel);
    __global const Light* l = &sc->lights[li];
    float pmf = light_pmf(sc, li);
    if (pmf <= 0.0f) return ls;
    if (l->type == MLT_LIGHT_POINT) {
        float3 d = garr3(l->pos) - p;
        float d2 = dot(d, d);
        ls.dist = sqrt(d2); ls.dir = d / ls.dist;
        ls.Li = garr3(l->radiance) / d2;
        ls.pdf_w = pmf; ls.delta = 1;
        return ls;
    }
    if (l->type == MLT_LIGHT_CONSTANT) {
        ls.dir = sample_uniform_sphere(u);
        ls.Li = garr3(l->radiance);
        ls.pdf_w = pmf * MLT_INV_4PI;
        return ls;
    }
    if (l->type == MLT_LIGHT_ENVMAP) {
        float sin_t;
        ls.dir = env_sample_dir(sc, l, u, &sin_t);
        float pdf_dummy;
        ls.Li = infinite_eval(sc, li, ls.dir, &pdf_dummy);
        ls.pdf_w = pdf_dummy;
        return ls;
    }
    float3 p_l, n_l;
    if (l->type == MLT_LIGHT_TRIANGLE) {
        float3 p0, p1, p2;
        tri_vertices(sc, l->prim, time, &p0, &p1, &p2);
        float2 b = sample_triangle_bary(u);
        p_l = (1.0f - b.x - b.y) * p0 + b.x * p1 + b.y * p2;
        n_l = normalize(cross(p1 - p0, p2 - p0));
        uint tf = sc->tri_info[l->prim].flags;
        if (tf & MLT_TRI_HAS_NORMALS) {
            uint i0 = sc->tri_vidx[3 * l->prim], i1 = sc->tri_vidx[3 * l->prim + 1], i2 = sc->tri_vidx[3 * l->prim + 2];
            float3 n = (1.0f - b.x - b.y) * vload3(i0, sc->normals) + b.x * vload3(i1, sc->normals) + b.y * vload3(i2, sc->normals);
            if (length(n) > 0.0f) n_l = normalize(n);
        }
    } else {
        __global const Sphere* s = &sc->spheres[l->prim - sc->n_tris];
        float3 n = sample_uniform_sphere(u);
        p_l = sphere_center(s, time) + n * s->radius;
        n_l = (s->flags & MLT_SPHERE_FLIP) ? -n : n;
    }
    float3 d = p_l - p;
    float d2 = dot(d, d);
    if (d2 <= 0.0f) return ls;
    ls.dist = sqrt(d2); ls.dir = d / ls.dist;
    ls.Li = area_emitted(sc, li, n_l, -ls.dir);
    ls.pdf_w = area_pdf_w(sc, li, p, p_l, n_l, time);
    if (ls.pdf_w <= 0.0f) ls.Li = (float3)(0.0f);
    return ls;
}

#endif
