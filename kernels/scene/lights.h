/* Emitters: area lights on triangles and spheres (one-sided, emitting along the shading
 * normal, as Mitsuba's `area`), point and spot lights, directional lights, and one infinite
 * light (constant or envmap).
 * Light selection: light_cdf over Light entries (one per emitting triangle/sphere), built on
 * the host (mltcl/compile.py) as Mitsuba 3 does: each emitter with equal probability, the
 * triangles of an emitting mesh in proportion to their area. Densities (pdf_w) always use
 * the geometric normal; the shading normal only decides the emitting side. */
#ifndef MLT_LIGHTS_H
#define MLT_LIGHTS_H

/* Light.type codes MLT_LIGHT_*: common/constants.h */

typedef struct {
    float3 Li;       /* radiance (or intensity / d^2 for point lights) arriving at the shading point */
    float3 dir;      /* unit direction from the shading point toward the light */
    float dist;      /* distance to the light sample (MLT_INF for infinite lights) */
    float pdf_w;     /* selection pmf x solid-angle density (delta lights: pmf only) */
    int delta;
    uint light;      /* the emitter sampled (NULL_INDEX: none) */
    float3 p, n;     /* the point sampled on it and its geometric normal (area lights) */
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

/* ---------------------------------------------------------------- point and spot lights
 * A spot (Mitsuba 3's `spot`) is a point light whose intensity falls off with the angle
 * theta to its axis (local +z): 1 within the beam width, linearly in theta down to 0 at the
 * cutoff angle (Light.cutoff; Light.scale = 1 / (cutoff - beam width)), 0 beyond. */
MLT_INLINE int light_is_point(uint type) { return type == MLT_LIGHT_POINT || type == MLT_LIGHT_SPOT; }

/* Intensity (W/sr) that point or spot light l sends along unit world direction d_out. */
MLT_INLINE float3 point_intensity(__global const Light* l, float3 d_out)
{
    float3 I = garr3(l->radiance);
    if (l->type != MLT_LIGHT_SPOT) return I;
    float cos_t = l->to_local[6] * d_out.x + l->to_local[7] * d_out.y + l->to_local[8] * d_out.z;
    if (!(cos_t > cos(l->cutoff))) return (float3)(0.0f);
    return I * mlt_fmin((l->cutoff - acos(mlt_fmin(cos_t, 1.0f))) * l->scale, 1.0f);
}

/* A directional light (Mitsuba 3's `directional`): irradiance (Light.radiance) arriving
 * from one direction, infinitely far; Light.to_local's local +z is its direction of travel.
 * The unit direction toward it: */
MLT_INLINE float3 directional_to_light(__global const Light* l)
{
    return -(float3)(l->to_local[6], l->to_local[7], l->to_local[8]);
}

/* ---------------------------------------------------------------- envmap (lat-long)
 * Mitsuba 3: local direction v -> uv = (atan2(v.x, -v.z) / 2pi, acos(v.y) / pi), and the
 * radiance is bilinear between texels that sit at u = (i + 0.5) / w (periodic) and at
 * v = j / (h - 1) (first and last rows on the poles), as Mitsuba's envmap.
 * Sampling is piecewise constant over the w x (h - 1) cells between those texels (weight:
 * mean corner luminance x sin(theta), built on the host), so light sampling covers every
 * cell where the bilinear radiance is non-zero; eval and pdf use the same cell.
 * env_data[env_cdf ...]: marginal cdf (h), conditional cdfs (h - 1 rows of w + 1), then the
 * cell densities over the uv square ((h - 1) * w). */
MLT_INLINE float3 env_lookup(const SceneData* sc, __global const Light* l, float3 v_local,
                             uint* cell, float* sin_theta)
{
    uint w = l->env_w, hc = l->env_h - 1u;
    float u = atan2(v_local.x, -v_local.z) * MLT_INV_2PI;
    float cos_t = clamp(v_local.y, -1.0f, 1.0f);
    float v = acos(cos_t) * MLT_INV_PI;
    *sin_theta = safe_sqrt(1.0f - cos_t * cos_t);
    float x = u - 0.5f / (float)w;
    x = (x - mlt_floor(x)) * (float)w;
    float y = v * (float)hc;
    uint ix = min((uint)x, w - 1u), iy = min((uint)y, hc - 1u);
    float fx = clamp(x - (float)ix, 0.0f, 1.0f), fy = clamp(y - (float)iy, 0.0f, 1.0f);
    uint ix1 = ix + 1u == w ? 0u : ix + 1u;
    __global const float* t = sc->texels + l->env_tex;
    float3 v0 = (1.0f - fx) * vload3(iy * w + ix, t) + fx * vload3(iy * w + ix1, t);
    float3 v1 = (1.0f - fx) * vload3((iy + 1u) * w + ix, t) + fx * vload3((iy + 1u) * w + ix1, t);
    *cell = iy * w + ix;
    return ((1.0f - fy) * v0 + fy * v1) * l->scale;
}

/* The radiance an infinite emitter sends from direction d_world and the density of light
 * sampling picking that direction (pmf included). A directional light is a delta in
 * direction: its irradiance and its pmf, for the one direction it has (a path's emitter
 * vertex keeps that direction exactly; no ray can hit it). */
MLT_INLINE float3 infinite_eval(const SceneData* sc, uint li, float3 d_world, float* pdf_w)
{
    __global const Light* l = &sc->lights[li];
    float pmf = light_pmf(sc, li);
    if (l->type == MLT_LIGHT_DIRECTIONAL) {
        *pdf_w = pmf;
        return garr3(l->radiance);
    }
    if (l->type == MLT_LIGHT_CONSTANT) {
        *pdf_w = pmf * MLT_INV_4PI;
        return garr3(l->radiance);
    }
    float sin_t;
    uint cell;
    float3 Le = env_lookup(sc, l, light_to_local(l, d_world), &cell, &sin_t);
    uint hc = l->env_h - 1u;
    __global const float* pdf_uv = sc->env_data + l->env_cdf + (hc + 1u) + hc * (l->env_w + 1u);
    *pdf_w = sin_t > 0.0f ? pmf * pdf_uv[cell] / (2.0f * MLT_PI * MLT_PI * sin_t) : 0.0f;
    return Le;
}

MLT_INLINE float3 env_sample_dir(const SceneData* sc, __global const Light* l, float2 u)
{
    uint w = l->env_w, hc = l->env_h - 1u;
    __global const float* marg = sc->env_data + l->env_cdf;
    uint iy = sample_cdf(marg, hc, u.y);
    float ry = (u.y - marg[iy]) / mlt_fmax(marg[iy + 1] - marg[iy], 1e-30f);
    __global const float* cond = marg + (hc + 1u) + iy * (w + 1u);
    uint ix = sample_cdf(cond, w, u.x);
    float rx = (u.x - cond[ix]) / mlt_fmax(cond[ix + 1] - cond[ix], 1e-30f);
    float uu = ((float)ix + clamp(rx, 0.0f, 0.99999994f) + 0.5f) / (float)w;
    float vv = ((float)iy + clamp(ry, 0.0f, 0.99999994f)) / (float)hc;
    float phi = uu * 2.0f * MLT_PI, theta = vv * MLT_PI;
    float st = sin(theta);
    return light_to_world(l, (float3)(sin(phi) * st, cos(theta), -cos(phi) * st));
}

/* ---------------------------------------------------------------- area lights */
/* 1 - cos(theta_max) of the cone subtended by a sphere, from sin^2(theta_max) = r^2 / d^2,
 * without cancellation for small spheres */
MLT_INLINE float sphere_cone_one_minus_cos(float sin2_max)
{
    return sin2_max / (1.0f + safe_sqrt(1.0f - sin2_max));
}

/* Is p (squared distance dc2 from the centre) outside the sphere for light sampling? As
 * Mitsuba 3, the radius is nudged by ~1e-4 so that points on the surface itself count as
 * outside for an outward-facing sphere and as inside for a flip_normals one. */
MLT_INLINE int sphere_light_outside(__global const Sphere* s, float dc2)
{
    float ra = s->radius * ((s->flags & MLT_SPHERE_FLIP) ? 1.0001f : 0.9999f);
    return dc2 > ra * ra;
}

/* The side an area light's point emits to: its geometric normal ng turned toward ns. */
MLT_INLINE float3 emitting_normal(float3 ng, float3 ns) { return mlt_dot(ng, ns) < 0.0f ? -ng : ng; }

MLT_INLINE float3 area_emitted(const SceneData* sc, uint li, float3 ns, float3 w_out)
{
    return mlt_dot(ns, w_out) > 0.0f ? garr3(sc->lights[li].radiance) : (float3)(0.0f);
}

/* Solid-angle density of reaching surface point (p_l, n_l) of light li from p by light sampling. */
MLT_INLINE float area_pdf_w(const SceneData* sc, uint li, float3 p, float3 p_l, float3 n_l, float time)
{
    __global const Light* l = &sc->lights[li];
    float area = l->area;
    if (l->type == MLT_LIGHT_TRIANGLE) {
        float3 p0, p1, p2;
        tri_vertices(sc, l->prim, time, &p0, &p1, &p2);
        area = 0.5f * mlt_length(mlt_cross(p1 - p0, p2 - p0));
    }
    if (l->type == MLT_LIGHT_SPHERE) {
        /* from outside, spheres are sampled by the cone of directions they subtend
         * (as Mitsuba 3's sphere): uniform solid-angle density over that cone */
        __global const Sphere* s = &sc->spheres[l->prim - sc->n_tris];
        float3 dc = sphere_center(s, time) - p;
        float dc2 = mlt_dot(dc, dc), r2 = s->radius * s->radius;
        if (sphere_light_outside(s, dc2)) return light_pmf(sc, li) / (2.0f * MLT_PI * sphere_cone_one_minus_cos(r2 / dc2));
    }
    float3 d = p_l - p;
    float d2 = mlt_dot(d, d);
    float cos_l = mlt_fabs(mlt_dot(n_l, d)) / mlt_sqrt(d2);
    if (cos_l <= 0.0f || area <= 0.0f) return 0.0f;
    return light_pmf(sc, li) * d2 / (area * cos_l);
}

/* The light u_sel picks from light_cdf, with its selection pmf; NULL_INDEX when the scene
 * has none or the pick has zero probability. */
MLT_INLINE uint light_pick(const SceneData* sc, float u_sel, float* pmf)
{
    *pmf = 0.0f;
    if (sc->n_lights == 0u) return NULL_INDEX;
    uint li = sample_cdf(sc->light_cdf, sc->n_lights, u_sel);
    *pmf = light_pmf(sc, li);
    return *pmf > 0.0f ? li : NULL_INDEX;
}

/* Sample a light for shading point p at normalised time. u_sel picks the light, u a point. */
MLT_SHADING_INLINE LightSample light_sample(const SceneData* sc, float3 p, float time, float u_sel, float2 u)
{
    LightSample ls;
    ls.Li = (float3)(0.0f); ls.pdf_w = 0.0f; ls.delta = 0; ls.dist = MLT_INF; ls.dir = (float3)(0.0f, 0.0f, 1.0f);
    ls.light = NULL_INDEX; ls.p = p; ls.n = ls.dir;
    float pmf;
    uint li = light_pick(sc, u_sel, &pmf);
    if (li == NULL_INDEX) return ls;
    __global const Light* l = &sc->lights[li];
    ls.light = li;
    if (light_is_point(l->type)) {
        float3 d = garr3(l->pos) - p;
        float d2 = mlt_dot(d, d);
        ls.dist = mlt_sqrt(d2); ls.dir = d / ls.dist;
        ls.Li = point_intensity(l, -ls.dir) / d2;
        ls.pdf_w = pmf; ls.delta = 1;
        ls.p = garr3(l->pos);
        return ls;
    }
    if (l->type == MLT_LIGHT_CONSTANT) {
        ls.dir = sample_uniform_sphere(u);
        ls.Li = garr3(l->radiance);
        ls.pdf_w = pmf * MLT_INV_4PI;
        return ls;
    }
    if (l->type == MLT_LIGHT_DIRECTIONAL) {
        ls.dir = directional_to_light(l);
        ls.n = ls.dir;
        ls.Li = garr3(l->radiance);
        ls.pdf_w = pmf; ls.delta = 1;
        return ls;
    }
    if (l->type == MLT_LIGHT_ENVMAP) {
        ls.dir = env_sample_dir(sc, l, u);
        ls.Li = infinite_eval(sc, li, ls.dir, &ls.pdf_w);
        return ls;
    }
    float3 p_l, n_l, ns_l;   /* point, geometric normal (densities), shading normal (emitting side) */
    if (l->type == MLT_LIGHT_TRIANGLE) {
        float3 p0, p1, p2;
        tri_vertices(sc, l->prim, time, &p0, &p1, &p2);
        float2 b = sample_triangle_bary(u);
        p_l = (1.0f - b.x - b.y) * p0 + b.x * p1 + b.y * p2;
        n_l = mlt_normalize(mlt_cross(p1 - p0, p2 - p0));
        ns_l = tri_shading_normal(sc, l->prim, b.x, b.y, n_l);
    } else {
        __global const Sphere* s = &sc->spheres[l->prim - sc->n_tris];
        float3 c = sphere_center(s, time);
        float3 dc = c - p;
        float dc2 = mlt_dot(dc, dc), r2 = s->radius * s->radius;
        float3 n;
        if (sphere_light_outside(s, dc2)) {
            /* outside: uniform in the subtended cone (Mitsuba 3 sphere::sample_direction) */
            float sin2_max = r2 / dc2, inv_sin_max = mlt_rsqrt(sin2_max);
            float omc = u.x * sphere_cone_one_minus_cos(sin2_max);   /* 1 - cos(theta) */
            float cos_t = 1.0f - omc, sin2_t = omc * (2.0f - omc);
            /* angle at the centre between -dc and the surface normal of the sample */
            float cos_a = sin2_t * inv_sin_max + cos_t * safe_sqrt(1.0f - sin2_t * inv_sin_max * inv_sin_max);
            float sin_a = safe_sqrt(1.0f - cos_a * cos_a);
            float2 sc = mlt_sincos_2pi(u.y);
            Frame fr = frame_from_normal(-dc * mlt_rsqrt(dc2));
            n = mlt_normalize(frame_to_world(&fr, (float3)(sin_a * sc.y, sin_a * sc.x, cos_a)));
        } else {
            n = sample_uniform_sphere(u);
        }
        p_l = c + n * s->radius;
        n_l = (s->flags & MLT_SPHERE_FLIP) ? -n : n;
        ns_l = n_l;
    }
    float3 d = p_l - p;
    float d2 = mlt_dot(d, d);
    if (d2 <= 0.0f) return ls;
    ls.dist = mlt_sqrt(d2); ls.dir = d / ls.dist;
    ls.p = p_l; ls.n = emitting_normal(n_l, ns_l);
    ls.Li = area_emitted(sc, li, ns_l, -ls.dir);
    ls.pdf_w = area_pdf_w(sc, li, p, p_l, n_l, time);
    if (ls.pdf_w <= 0.0f) ls.Li = (float3)(0.0f);
    /* a shadow ray grazing a sphere's silhouette can hit the light's own surface slightly
     * before the sample point (float error of the near root ~ sqrt(eps) r): stop it short by
     * a relative margin, as Mitsuba 3's ShadowEpsilon (~1e-3) does */
    if (l->type == MLT_LIGHT_SPHERE) ls.dist *= 0.999f;
    return ls;
}

#endif
