/* Path-space MLT (integrators/pmlt.h): chains over path vertices. The program also holds
 * MMLT's engine kernels (integrators/mmlt.cl): the bootstrap is MMLT's (bootstrap sample i a
 * BDPT strategy of path length depth_lo + i mod n_depths, its weight n_strat w C), and a
 * chain starts from the path of the strategy its bootstrap sample drew (pmlt_init).
 *
 * Chain state (per chain c): PMLT_MAX_V path vertices (integrators/path_vertex.h, slot
 * c * PMLT_MAX_V + i, vertex-major on CPUs (aos = 1), word-major on GPUs), the vertex count,
 * the time, log I and the film position. */
#include "integrators/mmlt.cl"
#include "integrators/pmlt.h"

#define PMLT_SLOT_BASE(aos, c, i, n_chains) ((aos) ? ((size_t)(c) * PMLT_MAX_V + (i)) * MLT_PATH_VERTEX_WORDS \
                                                   : (size_t)(c) * PMLT_MAX_V + (i))
#define PMLT_SLOT_STRIDE(aos, n_chains) ((aos) ? (size_t)1 : (size_t)(n_chains) * PMLT_MAX_V)

/* The path of the strategy MMLT's sample (point ps, path length k) draws, in camera order;
 * its vertex count (0 when the strategy carries nothing) and, through *mmlt_I, the
 * sample's MMLT target luminance(n_strat w C), through *s_out its strategy's s. */
MLT_INLINE int pmlt_start_path(const SceneData* sc, const Pss* ps, float4 world, uint k, float2 film_scale,
                               PathVertex* z, float* time_out, float* mmlt_I, uint* s_out)
{
    *mmlt_I = 0.0f;
    *s_out = 0u;        /* a sample that carries nothing has s 0 (pmlt_check records it) */
    *time_out = 0.0f;
    float2 film = (float2)(0.0f);
    float3 L = mmlt_sample(sc, ps, world, k, film_scale, &film);
    *mmlt_I = luminance(L);
    if (!(max3(L) > 0.0f)) return 0;
    /* the same subpaths again (mmlt_sample keeps none) */
    float u[BD_FIXED_DIMS + 1u];
    pss_get_n(ps, BD_FILM_X, BD_FIXED_DIMS + 1u, u);
    film = (float2)(u[BD_FILM_X], u[BD_FILM_X + 1u]) * film_scale;
    uint n_strat = mmlt_strategies(k);
    uint s = k == 1u ? 0u : min((uint)(u[MMLT_DIM_STRATEGY] * (float)n_strat), n_strat - 1u);
    uint t = k + 1u - s;
    float time = u[BD_TIME];
    *time_out = time; *s_out = s;
    PathVertex cam[BDPT_CAM_CAP];
    PathVertex light[BDPT_LIGHT_CAP];
    BdLayout lay = mmlt_layout_of(k);
    if (bdpt_camera_subpath(sc, ps, &lay, film, (float2)(u[BD_LENS_U], u[BD_LENS_U + 1u]), time, t - 1u, MMLT_NO_RR,
                            cam) != t)
        return 0;
    if (s >= 2u && bdpt_light_subpath(sc, ps, &lay, world, time, s, MMLT_NO_RR, light) != s) return 0;
    if (t == 1u) {
        CameraSample cs;
        float ul[2];
        pss_get_n(ps, lay.conn_lens + BD_LENS_DIMS * (s - 1u), BD_LENS_DIMS, ul);
        if (!camera_sample_wi(sc->cam, light[s - 1u].p, (float2)(ul[0], ul[1]), &cs)) return 0;
        pmlt_camera_vertex(&z[0], cs.p_lens, garr3(sc->cam->axis_z));
    } else {
        for (uint i = 0u; i < t; ++i) z[i] = cam[i];
    }
    if (s == 0u) {
        PathVertex* e = &z[t - 1u];
        if (e->infinite) pmlt_light_vertex(e, e->light, e->p, e->ng, 1, 0);
        else pmlt_light_vertex(e, e->light, e->p, emitting_normal(e->ng, e->ns), 0, 1);
    } else if (s == 1u) {
        float un[3];
        pss_get_n(ps, lay.conn_nee + BD_NEE_DIMS * (t - 1u), BD_NEE_DIMS, un);
        LightSample ls = light_sample(sc, cam[t - 1u].p, time, un[0], (float2)(un[1], un[2]));
        int inf = light_is_infinite(sc, ls.light);
        pmlt_light_vertex(&z[t], ls.light, ls.p, inf ? ls.dir : ls.n, inf, !inf && !ls.delta);
    } else {
        for (uint j = 0u; j < s; ++j) z[t + j] = light[s - 1u - j];
    }
    z[t - 1u].delta = 0;
    if (s > 0u) z[t].delta = 0;
    return (int)(k + 1u);
}

/* BDPT's power-heuristic weight of strategy s for path z (n vertices) from its densities
 * (strategies as bdpt.h counts them: t >= 1, (1, 1) unused, no connection at a delta
 * vertex, a delta vertex's densities its lobe's probabilities as bdpt.h's; NEE's light
 * density taken as the light subpath origin's). */
MLT_INLINE float pmlt_mis_weight(const SceneData* sc, const PathVertex* z, int n, const float* pc, const float* pl, int s)
{
    float lp[PMLT_MAX_V + 1];
    float mx = PMLT_NEG_INF;
    for (int sp = 0; sp < n; ++sp) {
        int t = n - sp;
        lp[sp] = PMLT_NEG_INF;
        if (n == 2 && sp != 0) continue;
        if (sp > 0 && (!pmlt_connectible(sc, &z[t - 1]) || !pmlt_connectible(sc, &z[t]))) continue;
        float v = pmlt_log_split_pdf(pc, pl, 0, t, n);
        lp[sp] = v;
        mx = mlt_fmax(mx, v);
    }
    if (lp[s] == PMLT_NEG_INF) return 0.0f;
    float sum = 0.0f;
    for (int sp = 0; sp < n; ++sp)
        if (lp[sp] > PMLT_NEG_INF) sum += exp(2.0f * (lp[sp] - mx));
    return exp(2.0f * (lp[s] - mx)) / sum;
}

MLT_INLINE void pmlt_store(__global uint* verts, uint aos, uint c, uint n_chains, const PathVertex* z, int n)
{
    for (int i = 0; i < n; ++i)
        path_vertex_store(verts, PMLT_SLOT_BASE(aos, c, i, n_chains), PMLT_SLOT_STRIDE(aos, n_chains), &z[i]);
}

MLT_INLINE void pmlt_load(__global const uint* verts, uint aos, uint c, uint n_chains, PathVertex* z, int n)
{
    for (int i = 0; i < n; ++i)
        z[i] = path_vertex_load(verts, PMLT_SLOT_BASE(aos, c, i, n_chains), PMLT_SLOT_STRIDE(aos, n_chains));
}

/* The target I = g(pixel) Y(f) of a path (log; -inf for f = 0): importance holds g per
 * pixel (all 1 for Veach's I = Y(f); mltcl/integrators/importance.py); *g its value at the
 * path's film position. */
MLT_INLINE float pmlt_log_target(const SceneData* sc, __global const float* importance, const LogRgb* f, float2 film,
                                 float* g)
{
    *g = importance[camera_film_pixel(sc->cam, film)];
    float l = logrgb_log_I(f);
    return l > PMLT_NEG_INF && *g > 0.0f ? l + log(*g) : PMLT_NEG_INF;
}

/* Bootstrap sample i (MMLT's: point i of the bootstrap stream, path length k) from the path
 * its strategy drew (pmlt_start_path): MMLT's target luminance(n_strat w C) (*I_mmlt), the same from this
 * file's f, densities and MIS weight (returned), its strategy's s, vertex count (0: no
 * path) and film position. */
MLT_INLINE float pmlt_boot_sample(const SceneData* sc, float4 world, float short_edge, float2 film_scale, uint key,
                                  uint i, uint k,
                                  float* I_mmlt, uint* s, int* nz, float2* film, int* specular)
{
    Pss ps = pss_independent(key, i, 0u);
    PathVertex z[PMLT_MAX_V];
    float time;
    *film = (float2)(0.0f);
    *specular = 0;
    *nz = pmlt_start_path(sc, &ps, world, k, film_scale, z, &time, I_mmlt, s);
    if (*nz <= 0) return 0.0f;
    *specular = path_specular_only(z, (uint)*nz);
    LogRgb f;
    float pc[PMLT_MAX_V], pl[PMLT_MAX_V];
    if (!pmlt_eval(sc, world, short_edge, time, z, *nz, &f, film, pc, pl)) return 0.0f;
    int t = *nz - (int)*s;
    float lp = pmlt_log_split_pdf(pc, pl, 0, t, *nz);
    float w = pmlt_mis_weight(sc, z, *nz, pc, pl, (int)*s);
    return w > 0.0f ? (float)mmlt_strategies(k) * w * exp(logrgb_log_I(&f) - lp) : 0.0f;
}

/* Bootstrap samples index_base .. + n from their paths, a PMLT_CHECK record each: MMLT's
 * target luminance(n_strat w C), the same from this file's f, densities and MIS weight times
 * g at the path's pixel (the start weight g Y / p: chains start from samples resampled in
 * proportion, pmlt_init; with importance all 1 the check against BDPT; 0 for an E S+ L
 * path), the strategy's s, the vertex count (0: no path), the film position and whether
 * the path is E S+ L (bdpt.h path_specular_only). */
__kernel MLT_KERNEL_HINT void pmlt_check(MLT_KARGS_pmlt_check)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    MLT_TARGET_SETUP
    float I_mmlt;
    uint s;
    int nz, specular;
    float2 film = (float2)(0.0f);
    uint i = index_base + gid;
    float mine = pmlt_boot_sample(&sc, world, short_edge, film_scale, key, i, MLT_TARGET_TAG(i), &I_mmlt, &s, &nz,
                                  &film, &specular);
    __global float* row = out + PMLT_CHECK_FLOATS * gid;
    row[PMLT_CHECK_I_MMLT] = I_mmlt;
    row[PMLT_CHECK_WEIGHT] = mine > 0.0f ? mine * importance[camera_film_pixel(sc.cam, film)] : 0.0f;
    row[PMLT_CHECK_STRATEGY] = (float)s;
    row[PMLT_CHECK_VERTICES] = (float)nz;
    row[PMLT_CHECK_FILM_X] = film.x;
    row[PMLT_CHECK_FILM_Y] = film.y;
    row[PMLT_CHECK_SPECULAR] = (float)specular;
}

/* Chain c starts from bootstrap sample boot_index[c]. */
__kernel MLT_KERNEL_HINT void pmlt_init(MLT_KARGS_pmlt_init)
{
    uint c = get_global_id(0);
    if (c >= n_chains) return;
    MLT_TARGET_SETUP
    uint i = boot_index[c];
    Pss ps = pss_independent(key, i, 0u);
    PathVertex z[PMLT_MAX_V];
    float time, I_mmlt;
    uint s;
    int n = pmlt_start_path(&sc, &ps, world, MLT_TARGET_TAG(i), film_scale, z, &time, &I_mmlt, &s);
    LogRgb f;
    float2 film = (float2)(0.0f);
    float pc[PMLT_MAX_V], pl[PMLT_MAX_V];
    float g;
    float log_I = n > 0 && pmlt_eval(&sc, world, short_edge, time, z, n, &f, &film, pc, pl)
                ? pmlt_log_target(&sc, importance, &f, film, &g) : PMLT_NEG_INF;
    if (log_I == PMLT_NEG_INF) n = 0;
    pmlt_store(verts, aos, c, n_chains, z, n);
    chain_n[c] = (uint)n;
    chain_time[c] = time;
    chain_log_I[c] = log_I;
    vstore2(film, c, chain_film);
}

/* Advance every chain n_iter mutations (kinds picked with probabilities p_lens, p_caustic, the rest bidirectional), with
 * expected-value splats as the engine's (integrators/mlt_engine.h): mass = b w f / I, I = g Y(f) (pmlt_log_target).
 * Records: 2 n_iter + 1 slots per chain. A chain without a path (n < 3) records nothing. */
__kernel MLT_KERNEL_HINT void pmlt_run(MLT_KARGS_pmlt_run)
{
    uint c = get_global_id(0);
    if (c >= n_chains) return;
    MLT_TARGET_SETUP
    uint chain = chain_offset + c;
    __global float* my_rec = splat_chain_records(rec, c, n_iter);
    int nx = (int)chain_n[c];
    if (nx < 3) return;
    PathVertex x[PMLT_MAX_V], y[PMLT_MAX_V];
    float pcx[PMLT_MAX_V], plx[PMLT_MAX_V], pcy[PMLT_MAX_V], ply[PMLT_MAX_V];
    pmlt_load(verts, aos, c, n_chains, x, nx);
    float time = chain_time[c];
    LogRgb fx;
    float2 film_x = (float2)(0.0f);
    float g_x = 1.0f, g_y = 1.0f;
    float log_Ix = pmlt_eval(&sc, world, short_edge, time, x, nx, &fx, &film_x, pcx, plx)
                 ? pmlt_log_target(&sc, importance, &fx, film_x, &g_x) : PMLT_NEG_INF;
    float3 col_x = log_Ix > PMLT_NEG_INF ? fx.c / (luminance(fx.c) * g_x) : (float3)(0.0f);
    uint cnt[PMLT_NCOUNT];
    for (uint q = 0u; q < PMLT_NCOUNT; ++q) cnt[q] = counters[PMLT_NCOUNT * c + q];
    int max_v = min((int)max_vertices, (int)PMLT_MAX_V);
    float w_cur = 0.0f;
    float len_w[PMLT_MAX_V + 1];      /* recorded weight per vertex count (b_k / b in equilibrium) */
    __global float* my_len_w = len_weight + (size_t)(PMLT_MAX_V + 1) * c;
    for (int q = 0; q <= PMLT_MAX_V; ++q) len_w[q] = my_len_w[q];

    uint kinds_x = pmlt_kinds_applying(&sc, x, nx);
    float norm_x = pmlt_kind_norm(kinds_x, p_lens, p_caustic);
    for (uint step = 0u; step < n_iter; ++step) {
        uint it = iter_base + step;
        float u_kind = PMLT_U(PMLT_DIM_KIND);
        uint kind = norm_x > 0.0f ? pmlt_pick_kind(kinds_x, p_lens, p_caustic, norm_x, u_kind)
                  : u_kind < p_lens ? PMLT_KIND_LENS : u_kind < p_lens + p_caustic ? PMLT_KIND_CAUSTIC : PMLT_KIND_BIDIR;
        cnt[PMLT_CSTRIDE * kind + PMLT_COUNT_PROPOSED] += 1u;
        int ny, j;
        int4 desc;
        float time_y;
        int made = pmlt_propose(&sc, world, time, x, nx, film_x, kind, max_v, lens_r1, lens_r2, caustic_t1, caustic_t2,
                                key, chain, it, y, &ny, &desc, &j, &time_y);
        float a = 0.0f, log_Iy = PMLT_NEG_INF, norm_y = norm_x;
        uint kinds_y = kinds_x;
        LogRgb fy;
        float2 film_y = (float2)(0.0f);
        if (!made) {
            cnt[PMLT_CSTRIDE * kind + PMLT_COUNT_INVALID] += 1u;
        } else {
            if (pmlt_eval(&sc, world, short_edge, time_y, y, ny, &fy, &film_y, pcy, ply))
                log_Iy = pmlt_log_target(&sc, importance, &fy, film_y, &g_y);
            if (log_Iy == PMLT_NEG_INF) {
                cnt[PMLT_CSTRIDE * kind + PMLT_COUNT_ZERO] += 1u;
            } else {
                float log_t = pmlt_proposal_log_t(&sc, kind, x, nx, pcx, plx, y, ny, pcy, ply, desc, j, max_v);
                kinds_y = pmlt_kinds_applying(&sc, y, ny);
                norm_y = pmlt_kind_norm(kinds_y, p_lens, p_caustic);
                log_t += log(norm_x) - log(norm_y);             /* the kinds' selection (pmlt.h) */
                float log_r = log_Iy - log_Ix + log_t;
                a = log_Ix == PMLT_NEG_INF ? 1.0f : log_r >= 0.0f ? 1.0f : isnan(log_r) ? 0.0f : exp(log_r);
            }
        }
        w_cur += 1.0f - a;
        len_w[nx] += 1.0f - a;
        len_w[ny] += a;
        if (a > 0.0f && rng_float(key, chain, it, MLT_DIM_ACCEPT) < a) {
            if (w_cur > 0.0f && log_Ix > PMLT_NEG_INF) splat_write(my_rec, 2u * step, film_x, col_x * (b * w_cur));
            for (int q = 0; q < ny; ++q) x[q] = y[q];
            for (int q = 0; q < ny; ++q) { pcx[q] = pcy[q]; plx[q] = ply[q]; }
            nx = ny; time = time_y; fx = fy; log_Ix = log_Iy; film_x = film_y; g_x = g_y; norm_x = norm_y; kinds_x = kinds_y;
            col_x = fx.c / (luminance(fx.c) * g_x);
            w_cur = a;
            cnt[PMLT_CSTRIDE * kind + PMLT_COUNT_ACCEPTED] += 1u;
        } else if (a > 0.0f) {
            splat_write(my_rec, 2u * step + 1u, film_y, fy.c / (luminance(fy.c) * g_y) * (b * a));
        }
    }
    if (w_cur > 0.0f && log_Ix > PMLT_NEG_INF) splat_write(my_rec, 2u * n_iter, film_x, col_x * (b * w_cur));
    pmlt_store(verts, aos, c, n_chains, x, nx);
    chain_n[c] = (uint)nx;
    chain_time[c] = time;
    chain_log_I[c] = log_Ix;
    vstore2(film_x, c, chain_film);
    for (uint q = 0u; q < PMLT_NCOUNT; ++q) counters[PMLT_NCOUNT * c + q] = cnt[q];
    for (int q = 0; q <= PMLT_MAX_V; ++q) my_len_w[q] = len_w[q];
}
