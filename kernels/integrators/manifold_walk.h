/* Manifold exploration (Jakob and Marschner 2012, sec. 5): the path-space mutation kind
 * PATH_SPACE_KIND_MANIFOLD of integrators/path_space_mutations.h, for paths E S* D S+ L whose light end is a chain
 * of smooth interfaces (dielectric refractions and reflections, mirrors; at most
 * MLT_MANIFOLD_MAX vertices) from the first non-delta vertex D = z[j] to a point y = z[n-1]
 * on an area emitter. That covers E D S+ L (caustics seen directly, a lamp behind glass) and
 * E S+ D S+ L (a surface seen and lit through glass).
 *
 * The move: the film point moves by r in [r1, r2] pixels (density ~ 1/r, as the lens
 * perturbation's), the camera-side specular bounces are retraced to a new D' (which must be
 * connectible), y stays where it is, and the light-side chain is walked from x's chain to the
 * chain between D' and y by Newton's method on the half-vector constraints (integrators/
 * manifold.h mf_newton). The chain must keep every vertex's lobe (reflection or refraction),
 * its edges must be clear.
 *
 * The ratio. In the measure of the other kinds (path_space_mutations.h: f holds each specular vertex's lobe
 * coefficient and the area factor conv of every edge; a delta is in the camera side's
 * direction), the multi-chain lens perturbation moves (film, direction at D) with a symmetric
 * density, so its target per d(film) d(omega_D) is f / Jl, Jl = path_space_lens_log_j over z[1 ..
 * n-1] (the density of the retraced vertices per film area and solid angle at D). This kind
 * moves (film, y) symmetrically (y held: a delta both ways), and per d(film) dA(y) the target
 * is f Jg / Jl, Jg = d(omega_D) / dA(y) the generalised geometry term of the chain D .. y
 * (mf_newton's J). Hence
 *   T(y -> x) / T(x -> y) = (Jg(y) / Jl(y)) / (Jg(x) / Jl(x)).
 * The walk is deterministic, so T(y -> x) > 0 only where the walk from y (D' back to D,
 * seeded with y's chain) returns x's chain: the proposal runs that reverse walk too (its J
 * is Jg(x)) and fails where it lands elsewhere (MF_SAME_TOL) or not at all.
 *
 * Randomness: rng(key, chain, it, PATH_SPACE_DIM_PERTURB_R / _PHI), the lens perturbation's. */
#ifndef MLT_MANIFOLD_WALK_H
#define MLT_MANIFOLD_WALK_H

#include "integrators/manifold.h"

/* Can the walk's chain hold vertex v? (a smooth one-sided dielectric with an IOR, or a
 * mirror; opaque: a mask's pass-through is no half-vector constraint; no bump or normal map:
 * mf_vertex's normal derivative does not see it) */
MLT_INLINE int mwalk_chain_material(const SceneData* sc, const PathVertex* v)
{
    if (v->type != VTX_SURFACE || !v->delta) return 0;
    __global const Material* m = &sc->materials[v->material];
    if ((m->flags & MLT_MAT_TWOSIDED) || m->tex_opacity != NULL_INDEX || m->opacity < 1.0f
        || m->tex_normal != NULL_INDEX)
        return 0;
    if (m->type == MLT_BSDF_CONDUCTOR) return 1;
    return m->type == MLT_BSDF_DIELECTRIC && m->ior != 1.0f;
}

/* Does the walk apply to x: E S* D S+ L, D = x[first non-delta] connectible, the chain after
 * it of 1 .. MLT_MANIFOLD_MAX vertices the walk can hold, the emitter an area light? */
MLT_INLINE int mwalk_applies(const SceneData* sc, const PathVertex* x, int nx)
{
    int j = path_space_next_non_delta(x, nx, 1);
    int k = nx - 2 - j;
    if (k < 1 || k > (int)MLT_MANIFOLD_MAX || !path_space_connectible(sc, &x[j])) return 0;
    const PathVertex* e = &x[nx - 1];
    if (e->type != VTX_LIGHT || e->infinite || !e->on_surface) return 0;
    for (int i = j + 1; i < nx - 1; ++i)
        if (!mwalk_chain_material(sc, &x[i])) return 0;
    return 1;
}

/* The IORs on the two sides of chain vertex p (shading normal ns, material m) toward a and b. */
MLT_INLINE void mwalk_etas(__global const Material* m, float3 p, float3 ns, float3 a, float3 b, MfVertex* mv)
{
    float ior = m->type == MLT_BSDF_DIELECTRIC ? m->ior : 1.0f;
    mv->eta_a = mlt_dot(a - p, ns) > 0.0f ? 1.0f : ior;
    mv->eta_b = mlt_dot(b - p, ns) > 0.0f ? 1.0f : ior;
}

/* The manifold chain of path z's vertices z[j + 1 .. n - 2] (their surfaces found again by
 * tracing each edge from the vertex before it; every hit must be the vertex, to MF_SAME_TOL
 * of the traced edge); 0 if one is not. */
MLT_INLINE int mwalk_chain_of(const SceneData* sc, const PathVertex* z, int n, int j, float time, MfChain* ch)
{
    ch->k = n - 2 - j;
    for (int i = 0; i < ch->k; ++i) {
        const PathVertex* a = &z[j + i];
        const PathVertex* v = &z[j + 1 + i];
        Ray r;
        r.o = ray_offset(a->p, a->ng, v->p - a->p);
        float3 d = v->p - r.o;
        float len = mlt_length(d);
        if (!(len > 0.0f)) return 0;
        r.d = d / len; r.tmin = 0.0f; r.tmax = MLT_INF; r.time = time;
        Hit h = bvh_intersect(sc, &r, 0);
        if (h.prim == NULL_INDEX) return 0;
        Surface s = surface_at(sc, &r, &h);
        if (s.material != v->material || mlt_length(s.p - v->p) > MF_SAME_TOL * len) return 0;
        MfVertex mv = mf_vertex(sc, &s, time);
        mwalk_etas(&sc->materials[s.material], s.p, s.ns, a->p, z[j + 2 + i].p, &mv);
        ch->v[i] = mv;
    }
    return 1;
}

/* Newton's method from chain ch (a solution for an earlier x0) to the chain between x0
 * (normal ng0) and the emitter point e: 1 with ch the solution and *J its geometry term
 * when it converges and every vertex keeps the lobe `reflect` (bit i: vertex i reflects). */
MLT_INLINE int mwalk_solve(const SceneData* sc, MfChain* ch, float3 x0, float3 ng0, const PathVertex* e, uint reflect,
                           float time, float* J)
{
    Frame fe = frame_from_normal(e->ng);
    if (!mf_newton(sc, ch, x0, ng0, e->p, fe.s, fe.t, time, J)) return 0;
    for (int i = 0; i < ch->k; ++i) {
        float3 a = i > 0 ? ch->v[i - 1].p : x0, b = i + 1 < ch->k ? ch->v[i + 1].p : e->p;
        float3 p = ch->v[i].p, ng = ch->v[i].ng;
        int r = (mlt_dot(a - p, ng) > 0.0f) == (mlt_dot(b - p, ng) > 0.0f);
        if (r != (int)((reflect >> i) & 1u)) return 0;
    }
    return 1;
}

/* Bit i: vertex j + 1 + i of z reflects. */
MLT_INLINE uint mwalk_lobes(const PathVertex* z, int n, int j)
{
    uint bits = 0u;
    for (int i = j + 1; i < n - 1; ++i)
        if (path_space_lobe_of(z, i)) bits |= 1u << (uint)(i - j - 1);
    return bits;
}

/* Is the solved chain ch path z's chain z[j + 1 .. n - 2] (manifold.h mf_chain_is, from D = z[j])? */
MLT_INLINE int mwalk_same_chain(const MfChain* ch, const PathVertex* z, int n, int j)
{
    int k = n - 2 - j;
    float3 p[MLT_MANIFOLD_MAX];
    for (int i = 0; i < k && i < (int)MLT_MANIFOLD_MAX; ++i) p[i] = z[j + 1 + i].p;
    return mf_chain_is(ch, z[j].p, p, k);
}

/* Are vertices [lo, hi) of a and b the same (manifold.h mf_off_edge, on b's edges)? */
MLT_INLINE int mwalk_same_vertices(const PathVertex* a, const PathVertex* b, int lo, int hi)
{
    for (int i = lo; i < hi; ++i)
        if (mf_off_edge(a[i].p, b[i].p, b[i - 1].p)) return 0;
    return 1;
}

/* y from x (at film point film_x) by the walk to film point `film` (deterministic: the move
 * given the film point); *log_t = log T(y -> x) - log T(x -> y). 0: no path, or none that
 * the reverse move (the walk from y to film_x, made here as a chain at y would make it)
 * brings back to x. */
MLT_INLINE int mwalk_to(const SceneData* sc, float time, const PathVertex* x, int nx, float2 film_x, float2 film,
                        PathVertex* y, float* log_t)
{
    *log_t = 0.0f;
    if (!mwalk_applies(sc, x, nx)) return 0;
    __global const Camera* cam = sc->cam;
    if (!(film.x >= 0.0f && film.x < (float)cam->width && film.y >= 0.0f && film.y < (float)cam->height)) return 0;
    int j = path_space_next_non_delta(x, nx, 1);
    for (int i = 0; i < nx; ++i) y[i] = x[i];
    if (!path_space_retrace(sc, time, x, nx, 1, j, path_space_camera_dir(cam, y[0].p, film), y)) return 0;
    if (!path_space_connectible(sc, &y[j])) return 0;
    MfChain ch;
    if (!mwalk_chain_of(sc, x, nx, j, time, &ch)) return 0;
    uint lobes = mwalk_lobes(x, nx, j);
    const PathVertex* e = &x[nx - 1];
    float Jy, Jx;
    if (!mwalk_solve(sc, &ch, y[j].p, y[j].ng, e, lobes, time, &Jy)) return 0;
    for (int i = 0; i < ch.k; ++i) {
        const MfVertex* mv = &ch.v[i];
        PathVertex* v = &y[j + 1 + i];
        v->p = mv->p; v->ng = mv->ng; v->ns = mv->ns; v->uv = mv->uv; v->material = mv->material;
        v->wi = mlt_normalize(y[j + i].p - mv->p);
        v->delta = 1; v->infinite = 0; v->on_surface = 1;
    }
    for (int i = j; i < nx - 1; ++i)
        if (!path_space_visible(sc, &y[i], &y[i + 1], time)) return 0;
    /* the reverse move: D retraced from film_x, the chain walked from y's */
    PathVertex xr[PATH_SPACE_MAX_V];
    for (int i = 0; i < nx; ++i) xr[i] = y[i];
    if (!path_space_retrace(sc, time, y, nx, 1, j, path_space_camera_dir(cam, y[0].p, film_x), xr)
        || !mwalk_same_vertices(xr, x, 1, j + 1))
        return 0;
    MfChain back;
    if (!mwalk_chain_of(sc, y, nx, j, time, &back) || !mwalk_solve(sc, &back, xr[j].p, xr[j].ng, e, lobes, time, &Jx)
        || !mwalk_same_chain(&back, x, nx, j))
        return 0;
    *log_t = (path_space_lens_log_j(sc, x, nx - 1) - log(Jx)) - (path_space_lens_log_j(sc, y, nx - 1) - log(Jy));
    return mlt_isfinite(*log_t);
}

/* The walk with the film point moved by r ~ 1/r in [r1, r2] pixels (the lens
 * perturbation's draw). */
MLT_INLINE int mwalk_propose(const SceneData* sc, float time, const PathVertex* x, int nx, float2 film_x, float r1,
                             float r2, uint key, uint chain, uint it, PathVertex* y, float* log_t)
{
    *log_t = 0.0f;
    if (!mwalk_applies(sc, x, nx)) return 0;
    float r = r2 * exp(-log(r2 / r1) * PATH_SPACE_U(PATH_SPACE_DIM_PERTURB_R));
    float2 sc2 = mlt_sincos_2pi(PATH_SPACE_U(PATH_SPACE_DIM_PERTURB_PHI));
    return mwalk_to(sc, time, x, nx, film_x, film_x + r * (float2)(sc2.y, sc2.x), y, log_t);
}

#endif
