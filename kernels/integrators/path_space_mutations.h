/* Path-space Metropolis light transport (Veach and Guibas 1997; Veach's thesis, ch. 11):
 * the state of a chain is a light path z[0 .. n) in camera order, z[0] on the lens, z[n-1]
 * on an emitter (an emitter at infinity: a direction), n - 1 segments. Its contribution in
 * the area-product measure (radiance convention, as the path tracer measures it):
 *   f(z) = We(z0 -> z1) conv(z0 -> z1) * prod_{i=1}^{n-2} fs_i |ns_i . w_{i,i+1}| conv(z_i -> z_{i+1}) * Le(z_{n-1} -> z_{n-2})
 * with conv(a -> b) = |ng_b . w| / |b - a|^2 the solid-angle-to-area factor at b (1 for an
 * infinite vertex, 1 / d^2 for a point light) and We = pdf_lens * pdf_dir_w of the camera
 * (a film position uniform over the whole film, scene/camera.h), so that f(z) dA(z) equals the
 * primary-sample measure's L(u) du of the other integrators.
 *
 * Specular (delta) vertices: a vertex whose scattering event is a delta lobe has
 * z.delta = 1; its fs is the lobe's coefficient (scene/bsdf.h bsdf_delta_eval) and its sampling density
 * the lobe's discrete probability, so the deltas of f and of every density cancel in the
 * acceptance ratio (Veach 1997, sec. 8.3.2, 10.3.5). A connection (an edge not made by
 * tracing a sampled direction) can never touch a delta vertex.
 *
 * Densities per vertex (area measure, or discrete for the lens of a pinhole, delta lobes):
 *   pc[i]  of generating z_i from the camera side (given z_{i-1}, z_{i-2})
 *   pl[i]  of generating z_i from the light side (given z_{i+1}, z_{i+2})
 * BDPT's density of strategy (s, t) is prod_{i<t} pc[i] prod_{i>=t} pl[i], which the
 * bootstrap check (kernel path_space_check) compares with BDPT's own contributions.
 *
 * Mutations (each proposal returns log T(y->x) - log T(x->y); kernel path_space_run accepts):
 *   bidirectional  (sec. 11.4.2) delete the vertices [a, b) (and the edges around them: kd
 *                  >= 1 edges), add m = b - a + delta vertices (delta in {-1, 0, +1}), c' of
 *                  them from the camera side and m - c' from the light side, connect. T sums
 *                  over every split c' that could have made the new vertices.
 *   lens           (sec. 11.4.3) paths E S* D (D | L): move the film point by r ~ 1/r, retrace
 *                  the same specular bounces, reconnect to the next vertex.
 *   caustic        (sec. 11.4.4) paths E D S+ (D | L): turn the direction leaving the vertex
 *                  before the specular chain by theta ~ 1/theta, retrace, connect to the lens.
 *   manifold       (Jakob and Marschner 2012) paths E S* D S+ L: move the film point, retrace,
 *                  walk the light-side chain to the held emitter point by Newton's method
 *                  (integrators/manifold_walk.h).
 * Randomness: rng(key, chain, iteration, PATH_SPACE_DIM_*). */
#ifndef MLT_PATH_SPACE_MUTATIONS_H
#define MLT_PATH_SPACE_MUTATIONS_H

#include "integrators/path_vertex.h"
#include "integrators/path_space_split.h"

#define PATH_SPACE_MAX_V (MLT_BDPT_MAX_DEPTH + 1)
#define PATH_SPACE_NEG_INF (-INFINITY)

/* ---------------------------------------------------------------- contributions in log form
 * value = c * exp(lg), max3(c) = 1 (c = 0: the value is 0); products of many area factors
 * (1 / d^2 of short or long edges) stay in range. */
typedef struct { float3 c; float lg; } LogRgb;

MLT_INLINE LogRgb logrgb_one(void) { LogRgb v; v.c = (float3)(1.0f); v.lg = 0.0f; return v; }

MLT_INLINE void logrgb_mul(LogRgb* v, float3 x)
{
    v->c *= x;
    float m = max3(v->c);
    if (!(m > 0.0f) || !mlt_isfinite(m)) { v->c = (float3)(0.0f); v->lg = PATH_SPACE_NEG_INF; return; }
    v->c /= m;
    v->lg += log(m);
}

MLT_INLINE void logrgb_scale(LogRgb* v, float s)
{
    if (!(s > 0.0f) || !mlt_isfinite(s)) { v->c = (float3)(0.0f); v->lg = PATH_SPACE_NEG_INF; return; }
    v->lg += log(s);
}

/* log of the scalar target I = luminance(f) (-inf for 0) */
MLT_INLINE float logrgb_log_I(const LogRgb* v)
{
    float y = luminance(v->c);
    return y > 0.0f && v->lg > PATH_SPACE_NEG_INF ? log(y) + v->lg : PATH_SPACE_NEG_INF;
}

MLT_INLINE float path_space_log(float x) { return x > 0.0f ? log(x) : PATH_SPACE_NEG_INF; }

/* log of the density of generating vertices [lo, hi) with [lo, split) from the camera side
 * and [split, hi) from the light side: sum of log pc over the first, log pl over the rest
 * (BDPT's strategy (s, t) of an n-vertex path: lo = 0, split = t, hi = n) */
MLT_INLINE float path_space_log_split_pdf(const float* pc, const float* pl, int lo, int split, int hi)
{
    float v = 0.0f;
    for (int i = lo; i < split; ++i) v += path_space_log(pc[i]);
    for (int i = split; i < hi; ++i) v += path_space_log(pl[i]);
    return v;
}

/* log(exp(a) + exp(b)) */
MLT_INLINE float path_space_log_add(float a, float b)
{
    if (a == PATH_SPACE_NEG_INF) return b;
    if (b == PATH_SPACE_NEG_INF) return a;
    float m = mlt_fmax(a, b);
    return m + log(exp(a - m) + exp(b - m));
}

/* ---------------------------------------------------------------- vertices */
MLT_INLINE void path_space_camera_vertex(PathVertex* v, float3 p, float3 axis_z)
{
    v->type = VTX_CAMERA; v->p = p; v->ng = v->ns = axis_z; v->wi = (float3)(0.0f); v->beta = (float3)(1.0f);
    v->pdf_fwd = v->pdf_rev = 0.0f; v->uv = (float2)(0.0f); v->material = 0u; v->light = NULL_INDEX;
    v->delta = 0; v->infinite = 0; v->on_surface = 0;
}

/* The emitter end of a path: ng = ns = the emitting normal (infinite: the direction toward
 * the emitter; a point light: unused). */
MLT_INLINE void path_space_light_vertex(PathVertex* v, uint light, float3 p, float3 n_e, int infinite, int on_surface)
{
    v->type = VTX_LIGHT; v->light = light; v->p = p; v->ng = v->ns = n_e; v->wi = (float3)(0.0f);
    v->beta = (float3)(1.0f); v->pdf_fwd = v->pdf_rev = 0.0f; v->uv = (float2)(0.0f); v->material = 0u;
    v->delta = 0; v->infinite = infinite; v->on_surface = on_surface;
}

/* Can a connection edge end at v? (not at a delta event, not at a purely specular surface) */
MLT_INLINE int path_space_connectible(const SceneData* sc, const PathVertex* v)
{
    if (v->delta) return 0;
    if (v->type != VTX_SURFACE) return 1;
    return !bsdf_is_delta(&sc->materials[v->material]);
}

/* Solid-angle-to-area factor at b for a direction leaving a (pdf_w_to_area of a density 1). */
MLT_INLINE float path_space_conv(const PathVertex* a, const PathVertex* b) { return pdf_w_to_area(1.0f, a, b); }

/* Does v scatter by reflection (both directions on the same side of its surface)? */
MLT_INLINE int path_space_reflects(const PathVertex* v, float3 w_a, float3 w_b)
{
    return (mlt_dot(w_a, v->ng) > 0.0f) == (mlt_dot(w_b, v->ng) > 0.0f);
}

/* fs |ns . w_l| at surface vertex v between the directions toward the camera side (w_c)
 * and the light side (w_l), with the densities of sampling w_l from w_c (*p_cl) and w_c
 * from w_l (*p_lc); delta vertices by their lobe. */
MLT_INLINE float3 path_space_scatter(const SceneData* sc, const PathVertex* v, float3 w_c, float3 w_l, float* p_cl, float* p_lc)
{
    Frame fr = frame_from_normal(v->ns);
    float3 lc = frame_to_local(&fr, w_c), ll = frame_to_local(&fr, w_l);
    __global const Material* m = &sc->materials[v->material];
    if (v->delta) return bsdf_delta_eval(sc, m, v->uv, lc, ll, p_cl, p_lc);
    return bsdf_eval_bidir(sc, m, v->uv, lc, ll, MLT_TRANSPORT_RADIANCE, p_cl, p_lc);
}

/* ---------------------------------------------------------------- evaluation
 * The chains leave out the paths E S+ L (path_space_split.h path_specular_only; with -D
 * MLT_SPLIT_DIRECT also E S* D L, path_direct_only), which the path tracer renders apart: only a lens perturbation or a whole new path could move such a chain, and
 * their pixels, which are bright (a lamp seen through a window: 45% of glass-enclosed's
 * image mean), would take as large a share of the chains. */
/* f(z) h(z) (log form; h: path_space_split.h path_short_edge_h when short_edge > 0, the chains' share
 * of a path with a short edge), the film position, and pc / pl per vertex. Returns 0 when
 * f is 0, the path cannot be seen (off the film, nearer than the near clip) or is not the
 * chains' (path_side_only). Visibility is not tested: every edge is either traced or
 * tested when it is made. */
MLT_INLINE int path_space_eval(const SceneData* sc, float4 world, float short_edge, float time, const PathVertex* z,
                               uint n, LogRgb* f, float2* film, float* pc, float* pl)
{
    __global const Camera* cam = sc->cam;
    *f = logrgb_one();
    for (uint i = 0u; i < n; ++i) pc[i] = pl[i] = 0.0f;
    if (n < 2u || z[0].type != VTX_CAMERA || z[n - 1u].type != VTX_LIGHT) return 0;
    float3 d01 = vertex_dir(&z[0], &z[1]);
    if (!camera_film_pos(cam, z[0].p, d01, film)) return 0;
    if (!z[1].infinite) {
        float depth = mlt_dot(z[1].p - z[0].p, garr3(cam->axis_z));
        if (depth < cam->near_clip || depth > cam->far_clip) return 0;
    }
    float pdf_lens = 1.0f / camera_lens_area(cam);
    pc[0] = pdf_lens;
    pc[1] = camera_pdf_dir_w(cam, z[0].p, d01) * path_space_conv(&z[0], &z[1]);
    logrgb_scale(f, pdf_lens * pc[1]);
    for (uint i = 1u; i + 1u < n; ++i) {
        const PathVertex* v = &z[i];
        if (v->type != VTX_SURFACE || v->infinite) return 0;
        float p_cl, p_lc;
        float3 fs = path_space_scatter(sc, v, vertex_dir(v, &z[i - 1u]), vertex_dir(v, &z[i + 1u]), &p_cl, &p_lc);
        float conv = path_space_conv(v, &z[i + 1u]);
        logrgb_mul(f, fs * conv);
        pc[i + 1u] = p_cl * conv;
        if (i >= 2u) pl[i - 1u] = p_lc * path_space_conv(v, &z[i - 1u]);
    }
    const PathVertex* e = &z[n - 1u];
    float3 Le;
    if (e->infinite) {
        float pdf_w;
        Le = infinite_eval(sc, e->light, e->ng, &pdf_w);
        if (light_is_delta_dir(sc, e)) pc[n - 1u] = 0.0f;     /* no ray hits a directional light */
    } else if (!e->on_surface) {
        Le = point_intensity(&sc->lights[e->light], vertex_dir(e, &z[n - 2u]));   /* a point or spot light's */
        pc[n - 1u] = 0.0f;                                     /* no ray hits a point */
    } else {
        Le = mlt_dot(e->ng, vertex_dir(e, &z[n - 2u])) > 0.0f ? garr3(sc->lights[e->light].radiance) : (float3)(0.0f);
    }
    logrgb_mul(f, Le);
    pl[n - 1u] = light_pdf_origin(sc, e->light, e->ng, time);
    if (n >= 3u) pl[n - 2u] = vertex_pdf_light(sc, world, e, &z[n - 2u]);
    pl[0] = 0.0f;                                              /* no light path reaches the lens */
    if (short_edge > 0.0f) logrgb_scale(f, path_short_edge_h(z, n, z, 0u, short_edge));
    return f->lg > PATH_SPACE_NEG_INF && !path_side_only(sc, time, z, n, z, 0u);
}

/* ---------------------------------------------------------------- generating vertices */
/* Trace from vertex `from` along unit d; the hit is written to *v as a surface vertex, or,
 * when `as_light` (the path's emitter end), as a light vertex (a surface emitter, or the
 * infinite emitter when the ray escapes). Returns 0 when nothing usable is hit. */
MLT_INLINE int path_space_trace(const SceneData* sc, const PathVertex* from, float3 d, float time, int as_light, PathVertex* v)
{
    Ray r;
    r.d = d; r.time = time; r.tmin = 0.0f; r.tmax = MLT_INF;
    if (from->type == VTX_CAMERA) {
        float cz = mlt_dot(d, garr3(sc->cam->axis_z));
        if (!(cz > 0.0f)) return 0;
        r.o = from->p; r.tmin = sc->cam->near_clip / cz; r.tmax = sc->cam->far_clip / cz;
    } else {
        r.o = from->on_surface ? ray_offset(from->p, from->ng, d) : from->p;
    }
    Hit h = bvh_intersect(sc, &r, 0);
    if (h.prim == NULL_INDEX) {
        if (!as_light || sc->env_light == NULL_INDEX) return 0;
        path_space_light_vertex(v, sc->env_light, from->p, d, 1, 0);
        return 1;
    }
    Surface s = surface_at(sc, &r, &h);
    if (as_light) {
        if (s.light == NULL_INDEX) return 0;
        path_space_light_vertex(v, s.light, s.p, emitting_normal(s.ng, s.ns), 0, 1);
        return 1;
    }
    v->type = VTX_SURFACE; v->p = s.p; v->ng = s.ng; v->ns = s.ns; v->uv = s.uv; v->material = s.material;
    v->light = s.light; v->wi = -d; v->beta = (float3)(1.0f); v->pdf_fwd = v->pdf_rev = 0.0f;
    v->delta = 0; v->infinite = 0; v->on_surface = 1;
    return 1;
}

/* Sample a scattering direction at surface vertex v arriving from w_from (unit, toward
 * the vertex it was reached from); sets v->delta. lobe >= 0 forces a delta lobe
 * (1: reflection, 0: refraction) instead of sampling one. Returns 0 when none. */
MLT_INLINE int path_space_scatter_dir(const SceneData* sc, PathVertex* v, float3 w_from, float u_lobe, float2 u, int lobe,
                                      uint mode, float3* d)
{
    if (v->type != VTX_SURFACE) return 0;
    Frame fr = frame_from_normal(v->ns);
    float3 wi = frame_to_local(&fr, w_from);
    if (lobe >= 0) u_lobe = lobe ? 0.0f : 0x1.fffffep-1f;
    BsdfSample bs = bsdf_sample_mode(sc, &sc->materials[v->material], v->uv, wi, u_lobe, u, mode);
    if (!(bs.pdf_w > 0.0f) || !(max3(bs.weight) > 0.0f)) return 0;
    if (lobe >= 0 && (!bs.delta || ((wi.z > 0.0f) == (bs.wo.z > 0.0f)) != (lobe == 1))) return 0;
    v->delta = bs.delta;
    *d = normalize(frame_to_world(&fr, bs.wo));
    return 1;
}

/* The ray an emitter vertex sends along a sampled direction (area: cosine about n_e;
 * point: uniform, spot: its cone (emission.h); infinite: a point on the disk facing the
 * scene, world.w its radius). */
MLT_INLINE int path_space_emit_dir(const SceneData* sc, const PathVertex* e, float4 world, float2 u, PathVertex* origin,
                                   float3* d)
{
    *origin = *e;
    if (e->infinite) {
        Frame fr = frame_from_normal(e->ng);
        float2 q = sample_disk_concentric(u) * world.w;
        origin->p = world.xyz + e->ng * world.w + fr.s * q.x + fr.t * q.y;
        origin->on_surface = 0; origin->infinite = 0;
        *d = -e->ng;
        return 1;
    }
    if (!e->on_surface) { *d = point_light_sample_dir(&sc->lights[e->light], u); return 1; }
    Frame fr = frame_from_normal(e->ng);
    float3 dl = sample_cosine_hemisphere(u);
    if (!(dl.z > 0.0f)) return 0;
    *d = normalize(frame_to_world(&fr, dl));
    return 1;
}

/* A new emitter vertex, as light subpaths start it (scene/emission.h; its density is
 * light_pdf_origin): an area or point light's point from u, or an infinite light's
 * direction from u. */
MLT_INLINE int path_space_sample_light(const SceneData* sc, float4 world, float time, float u_sel, float2 u, PathVertex* e)
{
    EmissionSample es = light_sample_emission(sc, time, world, u_sel, u, u);
    if (!(es.pdf_pos > 0.0f) || !(es.pdf_dir > 0.0f)) return 0;
    if (es.infinite) path_space_light_vertex(e, es.light, world.xyz, -es.d, 1, 0);
    else path_space_light_vertex(e, es.light, es.p, es.n_e, 0, !es.delta_pos);
    return 1;
}

/* Film position -> unit direction from lens point p_lens (inverse of camera_film_pos). */
MLT_INLINE float3 path_space_camera_dir(__global const Camera* c, float3 p_lens, float2 film)
{
    float x = (1.0f - 2.0f * film.x / (float)c->width) * c->tan_half_x;
    float y = (1.0f - 2.0f * film.y / (float)c->height) * c->tan_half_y;
    float3 ax = garr3(c->axis_x), ay = garr3(c->axis_y), az = garr3(c->axis_z);
    float3 d;
    if (c->aperture_radius > 0.0f) {
        float3 focus = garr3(c->pos) + (ax * x + ay * y + az) * c->focus_distance;
        d = focus - p_lens;
    } else {
        d = ax * x + ay * y + az;
    }
    return mlt_normalize(d);
}

/* Is the connection edge a - b free? (b may be the lens or an emitter; clipped as BDPT's
 * connections are) */
MLT_INLINE int path_space_visible(const SceneData* sc, const PathVertex* a, const PathVertex* b, float time)
{
    if (a->type == VTX_CAMERA) { const PathVertex* t = a; a = b; b = t; }
    float clip = 0.0f;
    if (b->type == VTX_CAMERA) {
        float c = mlt_fabs(mlt_dot(vertex_dir(a, b), garr3(sc->cam->axis_z)));
        clip = c > 0.0f ? sc->cam->near_clip / c : 0.0f;
    } else if (b->type == VTX_LIGHT && !b->infinite && b->on_surface &&
               sc->lights[b->light].type == MLT_LIGHT_SPHERE) {
        clip = 1e-3f * mlt_length(b->p - a->p);
    } else if (a->type == VTX_LIGHT && !a->infinite && a->on_surface &&
               sc->lights[a->light].type == MLT_LIGHT_SPHERE) {
        const PathVertex* t = a; a = b; b = t;
        clip = 1e-3f * mlt_length(b->p - a->p);
    }
    return bdpt_visible(sc, a, b, time, clip);
}

/* ---------------------------------------------------------------- the bidirectional mutation
 * Deletion [a, b) of a path of n vertices: kd = b - a + 1 - [a == 0] - [b == n] edges,
 * chosen with probability q(kd) / Z(n), q = (0.25, 0.5, 2^-kd for kd >= 3) as Veach's p_d. */
MLT_INLINE float path_space_q_del(int kd) { return kd <= 0 ? 0.0f : kd == 1 ? 0.25f : kd == 2 ? 0.5f : exp2(-(float)kd); }
MLT_INLINE int path_space_kd(int a, int b, int n) { return b - a + 1 - (a == 0) - (b == n); }

MLT_INLINE float path_space_del_norm(int n)
{
    float z = 0.0f;
    for (int a = 0; a <= n; ++a)
        for (int b = a; b <= n; ++b) z += path_space_q_del(path_space_kd(a, b, n));
    return z;
}

MLT_INLINE float path_space_log_p_del(int a, int b, int n) { return log(path_space_q_del(path_space_kd(a, b, n)) / path_space_del_norm(n)); }

MLT_INLINE void path_space_pick_del(int n, float u, int* a_out, int* b_out)
{
    float target = u * path_space_del_norm(n), acc = 0.0f;
    *a_out = 0; *b_out = n;
    for (int a = 0; a <= n; ++a)
        for (int b = a; b <= n; ++b) {
            float q = path_space_q_del(path_space_kd(a, b, n));
            if (q > 0.0f) { *a_out = a; *b_out = b; }
            acc += q;
            if (acc > target && q > 0.0f) return;
        }
}

/* Probability of adding m = d + delta vertices where the d vertices [a, a + d) of a path
 * of n were deleted: delta in (-1, 0, +1) with weights (0.25, 0.5, 0.25), only d = 0 (an
 * edge alone) +1, renormalised over the choices that make a path of 3 .. max_v vertices
 * with at least one vertex to add when the lens point was deleted. */
MLT_INLINE float path_space_add_weight(int a, int d, int delta, int n, int max_v)
{
    int m = d + delta, ny = n - d + m;
    if (m < 0 || ny < 3 || ny > max_v || (a == 0 && m == 0)) return 0.0f;
    if (d == 0) return delta == 1 ? 1.0f : 0.0f;
    return delta == 0 ? 0.5f : (delta == 1 || delta == -1) ? 0.25f : 0.0f;
}

MLT_INLINE float path_space_p_add(int a, int d, int delta, int n, int max_v)
{
    float z = 0.0f;
    for (int e = -1; e <= 1; ++e) z += path_space_add_weight(a, d, e, n, max_v);
    return z > 0.0f ? path_space_add_weight(a, d, delta, n, max_v) / z : 0.0f;
}

/* log of the sum over splits of the m vertices [a, a + m) of path z (n vertices): c'' from
 * the camera side, m - c'' from the light side, each split with probability 1 / (m + 1)
 * (1 / m when a = 0: the camera side must make the lens point). */
MLT_INLINE float path_space_log_splits(const SceneData* sc, const PathVertex* z, int n, const float* pc, const float* pl,
                                       int a, int m)
{
    float total = PATH_SPACE_NEG_INF;
    for (int c = 0; c <= m; ++c) {
        if (a == 0 && c == 0) continue;                      /* nobody generates the lens point */
        int e1 = a + c - 1, e2 = a + c;                      /* the connection edge, if e2 < n */
        if (e2 < n && (!path_space_connectible(sc, &z[e1]) || !path_space_connectible(sc, &z[e2]))) continue;
        total = path_space_log_add(total, path_space_log_split_pdf(pc, pl, a, a + c, a + m));
    }
    return total - log((float)(m + 1 - (a == 0)));
}

/* Random numbers of iteration it of chain `chain` (dims PATH_SPACE_DIM_*: common/constants.h) */
#define PATH_SPACE_U(dim) rng_float(key, chain, it, (dim))
#define PATH_SPACE_UV(g, j) PATH_SPACE_U(PATH_SPACE_DIM_VERTEX_BASE + PATH_SPACE_DIM_VERTEX_DIMS * (uint)(g) + (j))

/* Propose y from x by deleting [a, b) and adding m vertices; *desc = (a, b, m). Returns 0
 * when the choice cannot make a path (the chain stays). *time_y: the proposal's time (a
 * new one only when every vertex is replaced). */
MLT_INLINE int path_space_bidir(const SceneData* sc, float4 world, float time, const PathVertex* x, int nx, int max_v,
                                uint key, uint chain, uint it, PathVertex* y, int* ny_out, int4* desc, float* time_y)
{
    int a, b;
    path_space_pick_del(nx, PATH_SPACE_U(PATH_SPACE_DIM_DEL), &a, &b);
    int d = b - a;
    float u_add = PATH_SPACE_U(PATH_SPACE_DIM_ADD), acc = 0.0f;
    int delta = 2;
    for (int e = -1; e <= 1 && delta == 2; ++e) {
        float p = path_space_p_add(a, d, e, nx, max_v);
        acc += p;
        if (p > 0.0f && (u_add < acc || e == 1)) delta = e;
    }
    if (delta == 2) {                        /* rounding left u_add above the last choice */
        for (int e = 1; e >= -1 && delta == 2; --e)
            if (path_space_p_add(a, d, e, nx, max_v) > 0.0f) delta = e;
    }
    int m = d + delta, ny = nx - d + m;
    *desc = (int4)(a, b, m, delta);
    if (delta == 2) return 0;                /* no length fits */
    int c_lo = a == 0;                       /* the camera side makes the lens point */
    int c = min(c_lo + (int)(PATH_SPACE_U(PATH_SPACE_DIM_SPLIT) * (float)(m + 1 - c_lo)), m);
    *time_y = (a == 0 && b == nx) ? PATH_SPACE_U(PATH_SPACE_DIM_TIME) : time;
    float t_y = *time_y;
    for (int i = 0; i < a; ++i) y[i] = x[i];
    for (int i = 0; i < nx - b; ++i) y[a + m + i] = x[b + i];
    __global const Camera* cam = sc->cam;
    for (int i = a; i < a + c; ++i) {
        int g = i - a;
        if (i == 0) {
            float3 p = garr3(cam->pos);
            if (cam->aperture_radius > 0.0f) {
                float2 l = sample_disk_concentric((float2)(PATH_SPACE_U(PATH_SPACE_DIM_LENS_U), PATH_SPACE_U(PATH_SPACE_DIM_LENS_V)))
                         * cam->aperture_radius;
                p += garr3(cam->axis_x) * l.x + garr3(cam->axis_y) * l.y;
            }
            path_space_camera_vertex(&y[0], p, garr3(cam->axis_z));
            continue;
        }
        float3 dir;
        if (i == 1) {
            float2 film = (float2)(PATH_SPACE_U(PATH_SPACE_DIM_FILM_X) * (float)cam->width, PATH_SPACE_U(PATH_SPACE_DIM_FILM_Y) * (float)cam->height);
            dir = path_space_camera_dir(cam, y[0].p, film);
        } else if (!path_space_scatter_dir(sc, &y[i - 1], vertex_dir(&y[i - 1], &y[i - 2]), PATH_SPACE_UV(g, 0),
                                           (float2)(PATH_SPACE_UV(g, 1), PATH_SPACE_UV(g, 2)), -1, MLT_TRANSPORT_RADIANCE, &dir)) {
            return 0;
        }
        if (!path_space_trace(sc, &y[i - 1], dir, t_y, i == ny - 1, &y[i])) return 0;
    }
    for (int i = a + m - 1; i >= a + c; --i) {
        int g = c + (a + m - 1 - i);
        if (i == ny - 1) {
            if (!path_space_sample_light(sc, world, t_y, PATH_SPACE_UV(g, 3), (float2)(PATH_SPACE_UV(g, 1), PATH_SPACE_UV(g, 2)), &y[i])) return 0;
            continue;
        }
        PathVertex* from = &y[i + 1];
        float3 dir;
        if (from->type == VTX_LIGHT) {
            PathVertex origin;
            if (!path_space_emit_dir(sc, from, world, (float2)(PATH_SPACE_UV(g, 1), PATH_SPACE_UV(g, 2)), &origin, &dir)) return 0;
            if (!path_space_trace(sc, &origin, dir, t_y, 0, &y[i])) return 0;
        } else {
            if (!path_space_scatter_dir(sc, from, vertex_dir(from, &y[i + 2]), PATH_SPACE_UV(g, 0),
                                        (float2)(PATH_SPACE_UV(g, 1), PATH_SPACE_UV(g, 2)), -1, MLT_TRANSPORT_IMPORTANCE, &dir))
                return 0;
            if (!path_space_trace(sc, from, dir, t_y, 0, &y[i])) return 0;
        }
    }
    int e2 = a + c;
    if (e2 < ny) {                   /* connect the two sides */
        y[e2 - 1].delta = 0; y[e2].delta = 0;
        if (!path_space_connectible(sc, &y[e2 - 1]) || !path_space_connectible(sc, &y[e2])) return 0;
        if (!path_space_visible(sc, &y[e2 - 1], &y[e2], t_y)) return 0;
    }
    *ny_out = ny;
    return 1;
}

/* log T(y -> x) - log T(x -> y) of a bidirectional proposal desc = (a, b, m, delta). */
MLT_INLINE float path_space_bidir_log_t(const SceneData* sc, const PathVertex* x, int nx, const float* pcx, const float* plx,
                                        const PathVertex* y, int ny, const float* pcy, const float* ply, int4 desc,
                                        int max_v)
{
    int a = desc.x, b = desc.y, m = desc.z, delta = desc.w, d = b - a;
    float fwd = path_space_log_p_del(a, b, nx) + path_space_log(path_space_p_add(a, d, delta, nx, max_v))
              + path_space_log_splits(sc, y, ny, pcy, ply, a, m);
    float rev = path_space_log_p_del(a, a + m, ny) + path_space_log(path_space_p_add(a, m, -delta, ny, max_v))
              + path_space_log_splits(sc, x, nx, pcx, plx, a, d);
    return rev - fwd;
}

/* log of the Jacobian of a retraced chain: the density of z[1 .. j] per unit film area
 * (lens perturbation, from the camera side) ... */
MLT_INLINE float path_space_lens_log_j(const SceneData* sc, const PathVertex* z, int j)
{
    float lj = path_space_log(camera_pdf_dir_w(sc->cam, z[0].p, vertex_dir(&z[0], &z[1])) * path_space_conv(&z[0], &z[1]));
    for (int i = 2; i <= j; ++i) lj += path_space_log(path_space_conv(&z[i - 1], &z[i]));
    return lj;
}

/* ... and per unit solid angle at z[j] (caustic perturbation, from the light side). */
MLT_INLINE float path_space_caustic_log_j(const PathVertex* z, int j)
{
    float lj = 0.0f;
    for (int i = 1; i < j; ++i) lj += path_space_log(path_space_conv(&z[i + 1], &z[i]));
    return lj;
}

/* The lobe x uses at its specular vertex i (1: reflection, 0: refraction). */
MLT_INLINE int path_space_lobe_of(const PathVertex* x, int i)
{
    return path_space_reflects(&x[i], vertex_dir(&x[i], &x[i - 1]), vertex_dir(&x[i], &x[i + 1]));
}

/* The direction of the ray path_space_trace casts from `from` that meets `to`: from the offset
 * origin (ray_offset) when `from` is on a surface. A perturbation turns about this one, not
 * about the vertex-to-vertex direction, so the reverse turn (about the direction the
 * proposal traced) is the same angle: turning about the vertex direction makes theta and
 * its reverse differ by up to 5e-5 rad, which near theta1 = 1e-4 breaks detailed balance
 * (tests/statistical/test_path_space_balance.py). */
MLT_INLINE float3 path_space_traced_dir(const PathVertex* from, const PathVertex* to)
{
    float3 d = vertex_dir(from, to);
    if (!from->on_surface) return d;
    return mlt_normalize(to->p - ray_offset(from->p, from->ng, d));
}

/* A unit direction turned away from w by theta in [t1, t2] (density ~ 1/theta) and a
 * uniform azimuth: a density that depends on the angle between them only (symmetric). */
MLT_INLINE float3 path_space_turn(float3 w, float t1, float t2, float u_theta, float u_phi)
{
    float theta = t2 * exp(-log(t2 / t1) * u_theta);
    float2 phi = mlt_sincos_2pi(u_phi);
    Frame fr = frame_from_normal(w);
    float st = sin(theta);
    return mlt_normalize(frame_to_world(&fr, (float3)(st * phi.y, st * phi.x, cos(theta))));
}

/* ---------------------------------------------------------------- the kinds
 * A chain picks among the kinds that apply to its path: bidirectional always, the lens
 * perturbation where the first non-specular vertex after the lens is connectible or the
 * emitter, the caustic perturbation on E D S+ (D | L). The engine (mlt/engine.h) picks
 * among them in proportion to their p and carries the ratio of the choices into a. */
/* The first vertex from `from` on that is not a delta event, or the emitter (nx - 1). */
MLT_INLINE int path_space_next_non_delta(const PathVertex* x, int nx, int from)
{
    int j = from;
    while (j < nx - 1 && x[j].delta) ++j;
    return j;
}

/* Can a traced ray end at emitter vertex e? (an area light's point, an infinite light that
 * is not a direction: not a point, spot or directional light) */
MLT_INLINE int path_space_hittable_emitter(const SceneData* sc, const PathVertex* e)
{
    return e->on_surface || (e->infinite && !light_is_delta_dir(sc, e));
}

/* Does the lens perturbation of x retrace up to its emitter (no two non-delta vertices in a
 * row after the first one: every chain ends in a turn or at the emitter, none reconnects)? */
MLT_INLINE int path_space_lens_reaches_emitter(const PathVertex* x, int nx)
{
    int j = path_space_next_non_delta(x, nx, 1);
    while (j < nx - 1) {
        if (!x[j + 1].delta) return 0;
        j = path_space_next_non_delta(x, nx, j + 1);
    }
    return 1;
}

/* The lens perturbation applies where the first non-delta vertex after the lens is
 * connectible or the emitter, and, where its retrace ends at the emitter, a ray can hit that
 * emitter: else it would land on another, hittable, emitter, from which no move comes back. */
MLT_INLINE int path_space_lens_applies(const SceneData* sc, const PathVertex* x, int nx)
{
    int j = path_space_next_non_delta(x, nx, 1);
    if (!(j == nx - 1 || path_space_connectible(sc, &x[j]))) return 0;
    return !path_space_lens_reaches_emitter(x, nx) || path_space_hittable_emitter(sc, &x[nx - 1]);
}

MLT_INLINE int path_space_caustic_applies(const SceneData* sc, const PathVertex* x, int nx)
{
    if (nx < 4 || x[1].delta || !x[2].delta || !path_space_connectible(sc, &x[1])) return 0;
    int j = path_space_next_non_delta(x, nx, 2);
    return !x[j].delta && !x[j].infinite;
}

/* Retrace y[i .. j] of x's path (nx vertices) along dir from y[i - 1], every vertex before j
 * specular with x's lobe there (path_space_lobe_of); 0 when a ray misses or a lobe cannot be taken. */
MLT_INLINE int path_space_retrace(const SceneData* sc, float time, const PathVertex* x, int nx, int i, int j,
                                  float3 dir, PathVertex* y)
{
    for (; i <= j; ++i) {
        if (i >= 2 && y[i - 1].delta &&
            !path_space_scatter_dir(sc, &y[i - 1], vertex_dir(&y[i - 1], &y[i - 2]), 0.0f, (float2)(0.5f),
                                    path_space_lobe_of(x, i - 1), MLT_TRANSPORT_RADIANCE, &dir))
            return 0;
        if (!path_space_trace(sc, &y[i - 1], dir, time, i == nx - 1, &y[i])) return 0;
        if (i < j) y[i].delta = 1;         /* a specular vertex: its lobe is forced next */
    }
    return 1;
}

/* Lens perturbation of x = E S* D ..., with Veach's multi-chain extension (thesis sec.
 * 11.4.3-11.4.4): the film point moves by r in [r1, r2] pixels (density ~ 1/r) and the same
 * specular bounces are retraced to the first non-specular vertex z[j]. If z[j + 1] is not
 * specular, z[j] is reconnected to it (E S* D D: the lens perturbation). Otherwise (E S* D S+
 * ...) the direction leaving z[j] toward the next specular chain turns by theta in [t1, t2]
 * (density ~ 1/theta), that chain is retraced too, and so on, until a vertex whose successor
 * is not specular (reconnected) or the emitter (which the last chain must hit). Every
 * perturbation is symmetric, so T(y -> x) / T(x -> y) is the ratio of the Jacobians of the
 * retraced vertices (path_space_lens_log_j over z[1 .. *j_out]). */
MLT_INLINE int path_space_lens(const SceneData* sc, float time, const PathVertex* x, int nx, float2 film_x, float r1, float r2,
                               float t1, float t2, uint key, uint chain, uint it, PathVertex* y, int* j_out)
{
    int j = path_space_next_non_delta(x, nx, 1);
    *j_out = j;
    if (!path_space_lens_applies(sc, x, nx)) return 0;
    float r = r2 * exp(-log(r2 / r1) * PATH_SPACE_U(PATH_SPACE_DIM_PERTURB_R));
    float2 sc2 = mlt_sincos_2pi(PATH_SPACE_U(PATH_SPACE_DIM_PERTURB_PHI));
    float2 film = film_x + r * (float2)(sc2.y, sc2.x);
    __global const Camera* cam = sc->cam;
    if (!(film.x >= 0.0f && film.x < (float)cam->width && film.y >= 0.0f && film.y < (float)cam->height)) return 0;
    for (int i = 0; i < nx; ++i) y[i] = x[i];
    float3 dir = path_space_camera_dir(cam, y[0].p, film);
    int i = 1, k = 0;
    for (;;) {
        /* retrace up to the non-specular vertex j: from the lens or a turned direction at i - 1 */
        if (!path_space_retrace(sc, time, x, nx, i, j, dir, y)) return 0;
        if (j == nx - 1) break;                 /* the emitter was hit */
        if (!x[j + 1].delta) {                  /* E S* D D: reconnect */
            if (!path_space_connectible(sc, &y[j]) || !path_space_connectible(sc, &x[j + 1])) return 0;
            if (!path_space_visible(sc, &y[j], &y[j + 1], time)) return 0;
            break;
        }
        /* E S* D S+ ...: turn the direction toward the next specular chain */
        if (!path_space_connectible(sc, &y[j])) return 0;
        int j2 = path_space_next_non_delta(x, nx, j + 1);
        ++k;
        dir = path_space_turn(path_space_traced_dir(&x[j], &x[j + 1]), t1, t2, PATH_SPACE_UV(k, 0), PATH_SPACE_UV(k, 1));
        y[j].delta = 0;
        if (!path_space_trace(sc, &y[j], dir, time, j + 1 == nx - 1, &y[j + 1])) return 0;
        if (j + 1 < j2) y[j + 1].delta = 1;
        i = j + 2;
        j = j2;
        *j_out = j;
    }
    return 1;
}

/* Caustic perturbation of x = E D S+ (D | L) ... (j = the first non-specular vertex after
 * the specular chain): the direction from z[j] toward z[j - 1] turns by theta in [t1, t2]
 * (density ~ 1/theta), the same specular bounces are retraced to a new z[1], which is
 * connected to the lens. */
MLT_INLINE int path_space_caustic(const SceneData* sc, float time, const PathVertex* x, int nx, float t1, float t2,
                                  uint key, uint chain, uint it, PathVertex* y, int* j_out)
{
    *j_out = 0;
    if (!path_space_caustic_applies(sc, x, nx)) return 0;
    int j = path_space_next_non_delta(x, nx, 2);
    *j_out = j;
    float3 dir = path_space_turn(path_space_traced_dir(&x[j], &x[j - 1]), t1, t2, PATH_SPACE_U(PATH_SPACE_DIM_PERTURB_R),
                                 PATH_SPACE_U(PATH_SPACE_DIM_PERTURB_PHI));
    for (int i = 0; i < nx; ++i) y[i] = x[i];
    for (int i = j - 1; i >= 1; --i) {
        if (i < j - 1 && !path_space_scatter_dir(sc, &y[i + 1], vertex_dir(&y[i + 1], &y[i + 2]), 0.0f, (float2)(0.5f),
                                                 path_space_lobe_of(x, i + 1), MLT_TRANSPORT_IMPORTANCE, &dir))
            return 0;
        if (!path_space_trace(sc, &y[i + 1], dir, time, 0, &y[i])) return 0;
    }
    if (!path_space_connectible(sc, &y[1])) return 0;
    return path_space_visible(sc, &y[1], &y[0], time);
}

#include "integrators/manifold_walk.h"

/* The perturbations that apply to x: bit PATH_SPACE_KIND_LENS, bit PATH_SPACE_KIND_CAUSTIC, bit
 * PATH_SPACE_KIND_MANIFOLD (integrators/manifold_walk.h). */
MLT_INLINE uint path_space_kinds_applying(const SceneData* sc, const PathVertex* x, int nx)
{
    return (path_space_lens_applies(sc, x, nx) ? 1u << PATH_SPACE_KIND_LENS : 0u)
         | (path_space_caustic_applies(sc, x, nx) ? 1u << PATH_SPACE_KIND_CAUSTIC : 0u)
         | (mwalk_applies(sc, x, nx) ? 1u << PATH_SPACE_KIND_MANIFOLD : 0u);
}

/* ---------------------------------------------------------------- one proposal
 * y from x by mutation `kind` (the path-space plug-in's propose, path_space.cl, and
 * tests/statistical/test_path_space_balance.py's):
 * its vertex count and time, and what its ratio needs (*desc: the bidirectional mutation's
 * (a, b, m, delta), the manifold walk's log T(y -> x) - log T(x -> y) in desc.x as bits; *j:
 * the perturbation's last retraced vertex). 0: no path was made. */
MLT_INLINE int path_space_propose(const SceneData* sc, float4 world, float time, const PathVertex* x, int nx, float2 film_x,
                                  uint kind, int max_v, float lens_r1, float lens_r2, float t1, float t2, uint key, uint chain,
                                  uint it, PathVertex* y, int* ny, int4* desc, int* j, float* time_y)
{
    *ny = nx; *j = 0; *desc = (int4)(0); *time_y = time;
    if (kind == PATH_SPACE_KIND_BIDIR) return path_space_bidir(sc, world, time, x, nx, max_v, key, chain, it, y, ny, desc, time_y);
    if (kind == PATH_SPACE_KIND_LENS) return path_space_lens(sc, time, x, nx, film_x, lens_r1, lens_r2, t1, t2, key, chain, it, y, j);
    if (kind == PATH_SPACE_KIND_MANIFOLD) {       /* its ratio, computed with the move, in desc.x */
        float log_t;
        int ok = mwalk_propose(sc, time, x, nx, film_x, lens_r1, lens_r2, key, chain, it, y, &log_t);
        desc->x = as_int(log_t);
        return ok;
    }
    return path_space_caustic(sc, time, x, nx, t1, t2, key, chain, it, y, j);
}

/* log T(y -> x) - log T(x -> y) of a proposal path_space_propose made (the kinds' choice apart:
 * the engine's). */
MLT_INLINE float path_space_proposal_log_t(const SceneData* sc, uint kind, const PathVertex* x, int nx, const float* pcx,
                                           const float* plx, const PathVertex* y, int ny, const float* pcy, const float* ply,
                                           int4 desc, int j, int max_v)
{
    if (kind == PATH_SPACE_KIND_BIDIR) return path_space_bidir_log_t(sc, x, nx, pcx, plx, y, ny, pcy, ply, desc, max_v);
    if (kind == PATH_SPACE_KIND_LENS) return path_space_lens_log_j(sc, x, j) - path_space_lens_log_j(sc, y, j);
    if (kind == PATH_SPACE_KIND_MANIFOLD) return as_float(desc.x);
    return path_space_caustic_log_j(x, j) - path_space_caustic_log_j(y, j);
}

#endif
