/* Detailed balance of the manifold walk (kernels/integrators/manifold_walk.h), pairwise.
 *
 * Work-item (chain c, step s) takes the chain's path x, proposes y from it by the walk with
 * the random numbers path_space_run would use at iteration iter_base + s, and computes:
 *   - what path_space_run computes: log I(x), log I(y), the kind's log_t (with the engine's
 *     selection term log norm(x) - log norm(y)), and the same for the reverse move (the walk
 *     from y to x's film point: mwalk_to), which must remake x;
 *   - this file's own pieces of the ratio, from the pair alone: the structure (j, k, whether
 *     the walk applies, by the design's rule), the lens Jacobian Jl (camera density of the
 *     first edge and |cos| / d^2 of every later edge, the convention of path_space_mutations.h's f) and the
 *     generalised geometry term Jg = d(omega at D) / dA(y) by central differences of the
 *     direction D -> x_1 as the emitter point moves in its tangent plane (each moved chain
 *     solved by mf_newton; its own J unused), at x and at y.
 * The host (tests/statistical/test_manifold_walk_balance.py) compares in float64. */
#include "integrators/mmlt.cl"      /* the bootstrap (primary_sample_bootstrap) and layout the host uses */
#include "integrators/path_space.cl"
#include "tests/path_space_test.h"

#define MWT_NOUT 24u

/* The design's rule: E S* D S+ L, D the first non-delta vertex and connectible (its BSDF not
 * all delta), 1 .. MLT_MANIFOLD_MAX chain vertices of smooth one-sided opaque dielectrics (IOR
 * != 1) or conductors, the emitter an area light's point. *j: D's index. */
MLT_INLINE int mwt_applies(const SceneData* sc, const PathVertex* z, int n, int* j_out)
{
    int j = 1;
    while (j < n - 1 && z[j].delta) ++j;
    *j_out = j;
    int k = n - 2 - j;
    if (k < 1 || k > (int)MLT_MANIFOLD_MAX) return 0;
    if (z[j].type != VTX_SURFACE || z[j].delta || bsdf_is_delta(&sc->materials[z[j].material])) return 0;
    if (z[n - 1].type != VTX_LIGHT || z[n - 1].infinite || !z[n - 1].on_surface) return 0;
    for (int i = j + 1; i < n - 1; ++i) {
        __global const Material* m = &sc->materials[z[i].material];
        if (!z[i].delta || (m->flags & MLT_MAT_TWOSIDED) || m->tex_opacity != NULL_INDEX || m->opacity < 1.0f
            || m->tex_normal != NULL_INDEX)
            return 0;
        if (m->type != MLT_BSDF_CONDUCTOR && !(m->type == MLT_BSDF_DIELECTRIC && m->ior != 1.0f)) return 0;
    }
    return 1;
}

/* log Jl: the camera's direction density at z0 -> z1 times |ng_i . w| / d^2 for every edge
 * z_{i-1} -> z_i, i = 1 .. n-1. */
MLT_INLINE float mwt_log_jl(const SceneData* sc, const PathVertex* z, int n)
{
    float3 d01 = normalize(z[1].p - z[0].p);
    float l = log(camera_pdf_dir_w(sc->cam, z[0].p, d01));
    for (int i = 1; i < n; ++i) {
        float3 d = z[i].p - z[i - 1].p;
        float d2 = dot(d, d);
        l += log(fabs(dot(z[i].ng, d)) * rsqrt(d2) / d2);
    }
    return l;
}

/* log Jg = log |d(omega) / dy|: central differences of the direction z[j] -> x_1 as the
 * emitter point moves by +-h (3e-3 of the last edge) along its tangent frame, each moved chain
 * solved by mf_newton from z's (its J unused); -inf when one does not solve. */
MLT_INLINE float mwt_log_jg_fd(const SceneData* sc, const PathVertex* z, int n, int j, float time)
{
    MfChain ch;
    if (!mwalk_chain_of(sc, z, n, j, time, &ch)) return -INFINITY;
    const PathVertex* e = &z[n - 1];
    Frame fe = frame_from_normal(e->ng);
    float h = 3e-3f * length(e->p - z[n - 2].p);
    float3 dw[2];
    for (int a = 0; a < 2; ++a) {
        float3 ax = a ? fe.t : fe.s, w[2];
        for (int sgn = 0; sgn < 2; ++sgn) {
            MfChain c2 = ch;
            float J;
            if (!mf_newton(sc, &c2, z[j].p, z[j].ng, e->p + (sgn ? -h : h) * ax, fe.s, fe.t, time, &J))
                return -INFINITY;
            w[sgn] = normalize(c2.v[0].p - z[j].p);
        }
        dw[a] = (w[0] - w[1]) / (2.0f * h);
    }
    return log(length(cross(dw[0], dw[1])));
}

__kernel MLT_KERNEL_HINT void manifold_walk_test(MLT_KARGS_manifold_walk_test)
{
    PATH_SPACE_TEST_PROLOGUE(MWT_NOUT)
    PathVertex x2[PATH_SPACE_MAX_V];
    int jt;
    o[2] = (float)mwt_applies(&sc, x, nx, &jt) + 2.0f * (float)((path_space_kinds_applying(&sc, x, nx) >> PATH_SPACE_KIND_MANIFOLD) & 1u);
    o[19] = (float)jt; o[18] = (float)(nx - 2 - jt);
    o[22] = lens_r2 * exp(-log(lens_r2 / lens_r1) * PATH_SPACE_U(PATH_SPACE_DIM_PERTURB_R));     /* the drawn film distance */
    int max_v = min((int)max_vertices, (int)PATH_SPACE_MAX_V);
    int ny, j;
    int4 desc;
    float time_y;
    if (!path_space_propose(&sc, world, time, x, nx, film_x, PATH_SPACE_KIND_MANIFOLD, max_v, lens_r1, lens_r2, caustic_t1,
                      caustic_t2, key, chain, it, y, &ny, &desc, &j, &time_y))
        return;
    o[0] = 1.0f;
    float log_Iy = path_space_eval(&sc, world, short_edge, time_y, y, ny, &fy, &film_y, pcy, ply) ? logrgb_log_I(&fy)
                                                                                               : PATH_SPACE_NEG_INF;
    o[4] = log_Iy;
    o[15] = length(film_y - film_x);
    if (log_Iy == PATH_SPACE_NEG_INF) return;
    o[0] = 2.0f;
    float p[PATH_SPACE_NKIND];
    p[PATH_SPACE_KIND_BIDIR] = 0.0f; p[PATH_SPACE_KIND_LENS] = p_lens; p[PATH_SPACE_KIND_CAUSTIC] = p_caustic;
    p[PATH_SPACE_KIND_MANIFOLD] = p_manifold;
    float norm_x = mlt_kind_norm(path_space_kinds_applying(&sc, x, nx), p, PATH_SPACE_NKIND);
    float norm_y = mlt_kind_norm(path_space_kinds_applying(&sc, y, ny), p, PATH_SPACE_NKIND);
    o[16] = log(p_manifold / norm_x); o[17] = log(p_manifold / norm_y);
    float sel = log(norm_x) - log(norm_y);
    float log_t = path_space_proposal_log_t(&sc, PATH_SPACE_KIND_MANIFOLD, x, nx, pcx, plx, y, ny, pcy, ply, desc, j, max_v) + sel;
    o[5] = log_t;
    o[7] = log_Iy - log_Ix + log_t;
    /* the reverse move: the walk from y back to x's film point */
    float log_t_rev;
    o[6] = -INFINITY; o[8] = -INFINITY;
    if (mwalk_to(&sc, time_y, y, ny, film_y, film_x, x2, &log_t_rev)) {
        float err = 0.0f;
        for (int i = 1; i < nx; ++i) err = fmax(err, length(x2[i].p - x[i].p) / length(x[i].p - x[i - 1].p));
        o[9] = 1.0f; o[10] = err;

        o[6] = log_t_rev - sel;
        o[8] = log_Ix - log_Iy + o[6];
    }
    o[11] = mwt_log_jl(&sc, x, nx); o[12] = mwt_log_jl(&sc, y, ny);
    o[13] = mwt_log_jg_fd(&sc, x, nx, jt, time); o[14] = mwt_log_jg_fd(&sc, y, ny, jt, time_y);
}
