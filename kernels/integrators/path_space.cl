/* Path-space MLT (integrators/path_space_mutations.h): the path-space plug-in of the Metropolis engine
 * (mlt/engine.h), chains over path vertices. The bootstrap is MMLT's (integrators/mmlt.h:
 * bootstrap sample i a BDPT strategy of path length depth_lo + i mod n_depths, its weight
 * n_strat w C), and a chain starts from the path of the strategy its bootstrap sample drew
 * (path_space_init).
 *
 * Chain state (per chain c): PATH_SPACE_MAX_V path vertices (integrators/path_vertex.h, slot
 * c * PATH_SPACE_MAX_V + i, vertex-major on CPUs (aos = 1), word-major on GPUs), the vertex count,
 * the time, log I and the film position. */
#include "integrators/mmlt.h"
#include "integrators/path_space_mutations.h"

/* the kernels' parameters start with MLT_PATH_SPACE_TARGET_PARAMS: MMLT's target (its bootstrap) and short_edge */
#define MLT_TARGET_SETUP MMLT_SETUP
#define MLT_TARGET_TAG(i) MMLT_TAG(i)

#define PATH_SPACE_SLOT_BASE(aos, c, i, n_chains) ((aos) ? ((size_t)(c) * PATH_SPACE_MAX_V + (i)) * MLT_PATH_VERTEX_WORDS \
                                                         : (size_t)(c) * PATH_SPACE_MAX_V + (i))
#define PATH_SPACE_SLOT_STRIDE(aos, n_chains) ((aos) ? (size_t)1 : (size_t)(n_chains) * PATH_SPACE_MAX_V)

/* The path of the strategy MMLT's sample (point ps, path length k) draws, in camera order;
 * its vertex count (0 when the strategy carries nothing) and, through *mmlt_I, the
 * sample's MMLT target luminance(n_strat w C), through *s_out its strategy's s. With
 * camera_only (a camera-pool sample, PATH_SPACE_BOOT_CAMERA) the strategy is s = 0 whatever
 * the sample's strategy coordinate: its camera subpath of k segments, a path where it ends on
 * an emitter (*mmlt_I 0). */
MLT_INLINE int path_space_start_path(const SceneData* sc, const Pss* ps, float4 world, uint k, float2 film_scale,
                                     int camera_only, PathVertex* z, float* time_out, float* mmlt_I, uint* s_out)
{
    *mmlt_I = 0.0f;
    *s_out = 0u;        /* a sample that carries nothing has s 0 (path_space_check records it) */
    *time_out = 0.0f;
    float2 film = (float2)(0.0f);
    if (!camera_only) {
        float3 L = mmlt_sample(sc, ps, world, k, film_scale, &film);
        *mmlt_I = luminance(L);
        if (!(max3(L) > 0.0f)) return 0;
    }
    /* the same subpaths again (mmlt_sample keeps none) */
    float u[BD_FIXED_DIMS + 1u];
    pss_get_n(ps, BD_FILM_X, BD_FIXED_DIMS + 1u, u);
    film = (float2)(u[BD_FILM_X], u[BD_FILM_X + 1u]) * film_scale;
    uint n_strat = mmlt_strategies(k);
    uint s = camera_only || k == 1u ? 0u : min((uint)(u[MMLT_DIM_STRATEGY] * (float)n_strat), n_strat - 1u);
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
        path_space_camera_vertex(&z[0], cs.p_lens, garr3(sc->cam->axis_z));
    } else {
        for (uint i = 0u; i < t; ++i) z[i] = cam[i];
    }
    if (s == 0u) {
        PathVertex* e = &z[t - 1u];
        if (e->light == NULL_INDEX) return 0;       /* a camera-pool walk that ends off the emitters */
        if (e->infinite) path_space_light_vertex(e, e->light, e->p, e->ng, 1, 0);
        else path_space_light_vertex(e, e->light, e->p, emitting_normal(e->ng, e->ns), 0, 1);
    } else if (s == 1u) {
        float un[3];
        pss_get_n(ps, lay.conn_nee + BD_NEE_DIMS * (t - 1u), BD_NEE_DIMS, un);
        LightSample ls = light_sample(sc, cam[t - 1u].p, time, un[0], (float2)(un[1], un[2]));
        int inf = light_is_infinite(sc, ls.light);
        path_space_light_vertex(&z[t], ls.light, ls.p, inf ? ls.dir : ls.n, inf, !inf && !ls.delta);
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
MLT_INLINE float path_space_mis_weight(const SceneData* sc, const PathVertex* z, int n, const float* pc, const float* pl, int s)
{
    float lp[PATH_SPACE_MAX_V + 1];
    float mx = PATH_SPACE_NEG_INF;
    for (int sp = 0; sp < n; ++sp) {
        int t = n - sp;
        lp[sp] = PATH_SPACE_NEG_INF;
        if (n == 2 && sp != 0) continue;
        if (sp > 0 && (!path_space_connectible(sc, &z[t - 1]) || !path_space_connectible(sc, &z[t]))) continue;
        float v = path_space_log_split_pdf(pc, pl, 0, t, n);
        lp[sp] = v;
        mx = mlt_fmax(mx, v);
    }
    if (lp[s] == PATH_SPACE_NEG_INF) return 0.0f;
    float sum = 0.0f;
    for (int sp = 0; sp < n; ++sp)
        if (lp[sp] > PATH_SPACE_NEG_INF) sum += exp(2.0f * (lp[sp] - mx));
    return exp(2.0f * (lp[s] - mx)) / sum;
}

MLT_INLINE void path_space_store(__global uint* verts, uint aos, uint c, uint n_chains, const PathVertex* z, int n)
{
    for (int i = 0; i < n; ++i)
        path_vertex_store(verts, PATH_SPACE_SLOT_BASE(aos, c, i, n_chains), PATH_SPACE_SLOT_STRIDE(aos, n_chains), &z[i]);
}

MLT_INLINE void path_space_load(__global const uint* verts, uint aos, uint c, uint n_chains, PathVertex* z, int n)
{
    for (int i = 0; i < n; ++i)
        z[i] = path_vertex_load(verts, PATH_SPACE_SLOT_BASE(aos, c, i, n_chains), PATH_SPACE_SLOT_STRIDE(aos, n_chains));
}

/* The target I = g(pixel) Y(f) of a path (log; -inf for f = 0): importance holds g per
 * pixel (all 1 for Veach's I = Y(f); mltcl/integrators/importance.py); *g its value at the
 * path's film position. */
MLT_INLINE float path_space_log_target(const SceneData* sc, __global const float* importance, const LogRgb* f, float2 film,
                                       float* g)
{
    *g = importance[camera_film_pixel(sc->cam, film)];
    float l = logrgb_log_I(f);
    return l > PATH_SPACE_NEG_INF && *g > 0.0f ? l + log(*g) : PATH_SPACE_NEG_INF;
}

/* Bootstrap sample i (MMLT's: point i of the bootstrap stream, path length k) from the path
 * its strategy drew (path_space_start_path): MMLT's target luminance(n_strat w C) (*I_mmlt), the same from this
 * file's f, densities and MIS weight (returned), its strategy's s, vertex count (0: no
 * path) and film position. A camera-pool sample (i with PATH_SPACE_BOOT_CAMERA) draws s = 0
 * alone, so its weight is w f / p without MMLT's n_strat. */
MLT_INLINE float path_space_boot_sample(const SceneData* sc, float4 world, float short_edge, float2 film_scale, uint key,
                                        uint i, uint k,
                                        float* I_mmlt, uint* s, int* nz, float2* film, int* specular)
{
    Pss ps = pss_independent(key, i, 0u);
    PathVertex z[PATH_SPACE_MAX_V];
    float time;
    *film = (float2)(0.0f);
    *specular = 0;
    int camera_only = (i & PATH_SPACE_BOOT_CAMERA) != 0u;
    *nz = path_space_start_path(sc, &ps, world, k, film_scale, camera_only, z, &time, I_mmlt, s);
    if (*nz <= 0) return 0.0f;
    *specular = path_specular_only(z, (uint)*nz);
    LogRgb f;
    float pc[PATH_SPACE_MAX_V], pl[PATH_SPACE_MAX_V];
    if (!path_space_eval(sc, world, short_edge, time, z, *nz, &f, film, pc, pl)) return 0.0f;
    int t = *nz - (int)*s;
    float lp = path_space_log_split_pdf(pc, pl, 0, t, *nz);
    float w = path_space_mis_weight(sc, z, *nz, pc, pl, (int)*s);
    return w > 0.0f ? (float)(camera_only ? 1u : mmlt_strategies(k)) * w * exp(logrgb_log_I(&f) - lp) : 0.0f;
}

/* Bootstrap samples index_base .. + n from their paths, a PATH_SPACE_CHECK_RECORD record each: MMLT's
 * target luminance(n_strat w C), the same from this file's f, densities and MIS weight times
 * g at the path's pixel (the start weight g Y / p: chains start from samples resampled in
 * proportion, path_space_init; with importance all 1 the check against BDPT; 0 for an E S+ L
 * path), the strategy's s, the vertex count (0: no path), the film position and whether
 * the path is E S+ L (path_space_split.h path_specular_only). */
__kernel MLT_KERNEL_HINT void path_space_check(MLT_KARGS_path_space_check)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    MLT_TARGET_SETUP
    float I_mmlt;
    uint s;
    int nz, specular;
    float2 film = (float2)(0.0f);
    uint i = index_base + gid;
    float mine = path_space_boot_sample(&sc, world, short_edge, film_scale, key, i, MLT_TARGET_TAG(i), &I_mmlt, &s, &nz,
                                        &film, &specular);
    __global float* row = out + PATH_SPACE_CHECK_FLOATS * gid;
    row[PATH_SPACE_CHECK_I_MMLT] = I_mmlt;
    row[PATH_SPACE_CHECK_WEIGHT] = mine > 0.0f ? mine * importance[camera_film_pixel(sc.cam, film)] : 0.0f;
    row[PATH_SPACE_CHECK_STRATEGY] = (float)s;
    row[PATH_SPACE_CHECK_VERTICES] = (float)nz;
    row[PATH_SPACE_CHECK_FILM_X] = film.x;
    row[PATH_SPACE_CHECK_FILM_Y] = film.y;
    row[PATH_SPACE_CHECK_SPECULAR] = (float)specular;
}

/* Chain c starts from bootstrap sample boot_index[c]. */
__kernel MLT_KERNEL_HINT void path_space_init(MLT_KARGS_path_space_init)
{
    uint c = get_global_id(0);
    if (c >= n_chains) return;
    MLT_TARGET_SETUP
    uint i = boot_index[c];
    Pss ps = pss_independent(key, i, 0u);
    PathVertex z[PATH_SPACE_MAX_V];
    float time, I_mmlt;
    uint s;
    int n = path_space_start_path(&sc, &ps, world, MLT_TARGET_TAG(i), film_scale, (i & PATH_SPACE_BOOT_CAMERA) != 0u,
                                  z, &time, &I_mmlt, &s);
    LogRgb f;
    float2 film = (float2)(0.0f);
    float pc[PATH_SPACE_MAX_V], pl[PATH_SPACE_MAX_V];
    float g;
    float log_I = n > 0 && path_space_eval(&sc, world, short_edge, time, z, n, &f, &film, pc, pl)
                ? path_space_log_target(&sc, importance, &f, film, &g) : PATH_SPACE_NEG_INF;
    if (log_I == PATH_SPACE_NEG_INF) n = 0;
    path_space_store(verts, aos, c, n_chains, z, n);
    chain_n[c] = (uint)n;
    chain_time[c] = time;
    chain_log_I[c] = log_I;
    vstore2(film, c, chain_film);
}

/* ---------------------------------------------------------------- the plug-in
 * A chain's state: its path (n vertices, the time), the vertices' camera- and light-side
 * densities and g at its pixel; a proposal's also what its ratio needs (path_space_propose).
 * Kinds PATH_SPACE_KIND_* with probabilities kind_p (kind 0, bidirectional, the rest); the target I = g Y(f)
 * is held as log I (path_space_log_target), eval's colour is f / I: mass = b w f / I. A chain
 * without a path (n < 3) records nothing. */
typedef struct {
    PathVertex z[PATH_SPACE_MAX_V];
    float pc[PATH_SPACE_MAX_V], pl[PATH_SPACE_MAX_V];
    int n;
    float time, g;
    int4 desc;
    int j;
} PathState;

/* log I of x (PATH_SPACE_NEG_INF: f = 0), its colour f / I and film position; x's densities and g. */
MLT_INLINE float path_state_eval(const SceneData* sc, float4 world, float short_edge, __global const float* importance,
                                 PathState* x, float3* col, float2* film)
{
    LogRgb f;
    float v = path_space_eval(sc, world, short_edge, x->time, x->z, x->n, &f, film, x->pc, x->pl)
            ? path_space_log_target(sc, importance, &f, *film, &x->g) : PATH_SPACE_NEG_INF;
    *col = v > PATH_SPACE_NEG_INF ? f.c / (luminance(f.c) * x->g) : (float3)(0.0f);
    return v;
}

MLT_INLINE int path_state_load(const SceneData* sc, float4 world, float short_edge, __global const float* importance,
                               __global const uint* verts, __global const uint* chain_n,
                               __global const float* chain_time, uint aos, uint c, uint n_chains, PathState* x,
                               float* v, float3* col, float2* film)
{
    x->n = (int)chain_n[c];
    if (x->n < 3) return 0;
    path_space_load(verts, aos, c, n_chains, x->z, x->n);
    x->time = chain_time[c];
    x->g = 1.0f;
    *film = (float2)(0.0f);
    *v = path_state_eval(sc, world, short_edge, importance, x, col, film);
    return 1;
}

MLT_INLINE void path_state_commit(PathState* x, const PathState* y)
{
    for (int q = 0; q < y->n; ++q) x->z[q] = y->z[q];
    for (int q = 0; q < y->n; ++q) { x->pc[q] = y->pc[q]; x->pl[q] = y->pl[q]; }
    x->n = y->n; x->time = y->time; x->g = y->g;
}

#define MLT_PLUGIN_RUN path_space_run
#define MLT_PLUGIN_RUN_KARGS MLT_KARGS_path_space_run
/* the run kernel takes its film positions from the chains' paths: the scene without film_scale */
#define MLT_PLUGIN_SETUP MMLT_SCENE_SETUP \
    int max_v = min((int)max_vertices, (int)PATH_SPACE_MAX_V); \
    float len_w[PATH_SPACE_MAX_V + 1];      /* recorded weight per vertex count (b_k / b in equilibrium) */ \
    __global float* my_len_w = len_weight + (size_t)(PATH_SPACE_MAX_V + 1) * c; \
    for (int q = 0; q <= PATH_SPACE_MAX_V; ++q) len_w[q] = my_len_w[q];
#define MLT_PLUGIN_KINDS PATH_SPACE_NKIND
#define MLT_PLUGIN_KIND_P(p) \
    { (p)[PATH_SPACE_KIND_BIDIR] = 0.0f; for (uint k = 1u; k < PATH_SPACE_NKIND; ++k) (p)[k] = kind_p[k]; }
#define MLT_PLUGIN_DIM_KIND PATH_SPACE_DIM_KIND
#define MLT_PLUGIN_LOG_TARGET 1
#define MLT_STATE PathState
#define MLT_PROPOSAL PathState
#define MLT_PLUGIN_LOAD(x, v, col, film) \
    path_state_load(&sc, world, short_edge, importance, verts, chain_n, chain_time, aos, c, n_chains, (x), (v), \
                    (col), (film))
#define MLT_PLUGIN_STORE(x, v, col, film) \
    { path_space_store(verts, aos, c, n_chains, (x)->z, (x)->n); chain_n[c] = (uint)(x)->n; chain_time[c] = (x)->time; \
      chain_log_I[c] = (v); vstore2((film), c, chain_film); }
#define MLT_PLUGIN_APPLIES(x) path_space_kinds_applying(&sc, (x)->z, (x)->n)
#define MLT_PLUGIN_PROPOSE(x, film, kind, y) \
    path_space_propose(&sc, world, (x)->time, (x)->z, (x)->n, (film), (kind), max_v, lens_r1, lens_r2, caustic_t1, \
                       caustic_t2, key, chain, it, (y)->z, &(y)->n, &(y)->desc, &(y)->j, &(y)->time)
#define MLT_PLUGIN_EVAL(x, y, col, film, bad) path_state_eval(&sc, world, short_edge, importance, (y), (col), (film))
#define MLT_PLUGIN_LOG_T(kind, x, y) \
    path_space_proposal_log_t(&sc, (kind), (x)->z, (x)->n, (x)->pc, (x)->pl, (y)->z, (y)->n, (y)->pc, (y)->pl, (y)->desc, \
                              (y)->j, max_v)
#define MLT_PLUGIN_COMMIT(x, y) path_state_commit((x), (y))
#define MLT_PLUGIN_WEIGH(x, y, a) { len_w[(x)->n] += 1.0f - (a); len_w[(y)->n] += (a); }
#define MLT_PLUGIN_FINISH for (int q = 0; q <= PATH_SPACE_MAX_V; ++q) my_len_w[q] = len_w[q];

#include "mlt/engine.h"

/* norm(x) of the kinds that apply (path_space_kinds_applying), with probabilities p_lens,
 * p_caustic and the rest bidirectional (mlt/engine.h mlt_kind_norm). */
MLT_INLINE float path_space_kind_norm(uint kinds, float p_lens, float p_caustic)
{
    float p[3];
    p[PATH_SPACE_KIND_BIDIR] = 0.0f; p[PATH_SPACE_KIND_LENS] = p_lens; p[PATH_SPACE_KIND_CAUSTIC] = p_caustic;
    return mlt_kind_norm(kinds, p, 3u);
}
