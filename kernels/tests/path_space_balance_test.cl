/* Detailed balance of path-space MLT's mutations (kernels/integrators/path_space_mutations.h), pairwise.
 *
 * Work-item (chain c, step s) takes the chain's path x (as kernel path_space_init / path_space_run left
 * it), proposes y from it by mutation `kind` with the random numbers path_space_run would use at
 * iteration iter_base + s (rng(key, chain, it, dim)), and computes:
 *   - what path_space_run computes: log I(x), log I(y), the mutation's log_t = log T(y->x) -
 *     log T(x->y), log_r; and the same at y for the reverse move (the log_t a chain sitting
 *     at y would compute for proposing x: desc (a, a + m, d, -delta), or the Jacobians
 *     swapped), from which the host takes a(x->y) and a(y->x) as path_space_run does;
 *   - this file's own ABSOLUTE proposal densities T(x->y) and T(y->x), from the pair alone
 *     (the mutation's design, not its code): the kind's probability; whether the kind
 *     applies at the state and finds the same structure (specular chains, lobes) in both
 *     states; range limits (film distance r in [r1, r2]: density 1 / (2 pi r^2 ln(r2/r1))
 *     per pixel^2; turn angle theta in [t1, t2]: theta ~ 1/theta, per steradian
 *     1 / (2 pi theta sin(theta) ln(t2/t1))); the Jacobians from film area / solid angle to
 *     the area (pseudo-area across delta vertices: a factor |cos| / d^2 per traced edge, the
 *     convention of path_space_mutations.h's f) of the regenerated vertices; for the bidirectional mutation
 *     the deletion and addition probabilities and the sum over the splits;
 *   - for the Monte Carlo checks, the proposal's raw draw where it can be seen even when the
 *     proposal fails later: the film distance of the retraced first vertex (lens), the turn
 *     angle of the first retraced ray (caustic; lens turns), the description (bidir).
 * The host (tests/statistical/test_path_space_balance.py) does the comparisons in float64. */
#include "integrators/mmlt.cl"      /* the bootstrap (primary_sample_bootstrap) and layout the host uses */
#include "integrators/path_space.cl"
#include "tests/path_space_test.h"

#define BAL_NOUT 40u
#define BAL_PI 3.14159265358979f

/* -------------------------------------------------------------- the test's own geometry */
/* Same point (a kept vertex: bitwise copy) */
MLT_INLINE int bal_same(const PathVertex* a, const PathVertex* b)
{
    return a->type == b->type && a->p.x == b->p.x && a->p.y == b->p.y && a->p.z == b->p.z &&
           a->infinite == b->infinite && a->light == b->light;
}

MLT_INLINE float3 bal_dir(const PathVertex* a, const PathVertex* b)
{
    if (b->infinite) return b->ng;
    if (a->infinite) return -a->ng;
    return normalize(b->p - a->p);
}

/* dA(b) / d(omega at a): |ng_b . w| / d^2 on a surface, 1 / d^2 at a point, 1 at infinity */
MLT_INLINE float bal_g(const PathVertex* a, const PathVertex* b)
{
    if (b->infinite) return 1.0f;
    if (a->infinite) return b->on_surface ? fabs(dot(b->ng, -a->ng)) : 1.0f;
    float3 d = b->p - a->p;
    float d2 = dot(d, d);
    if (!(d2 > 0.0f)) return 0.0f;
    return (b->on_surface ? fabs(dot(b->ng, d)) / sqrt(d2) : 1.0f) / d2;
}

/* Angle between unit vectors, accurate for small angles. */
MLT_INLINE float bal_angle(float3 a, float3 b) { return 2.0f * asin(fmin(1.0f, 0.5f * length(a - b))); }

/* Film position (pixels) of direction d from lens point p_lens, and |d film / d omega|
 * (pixels^2 per steradian). Pinhole: the film is the plane at distance 1 over
 * [-tx, tx] x [-ty, ty] (path_space_camera_dir's map), so a pixel^2 is 4 tx ty / (W H) of plane
 * area, and a unit of plane area at angle theta off the axis subtends cos^3(theta) sr. */
MLT_INLINE int bal_film(__global const Camera* c, float3 p_lens, float3 d, float2* film, float* jac)
{
    float W = (float)c->width, H = (float)c->height;
    if (c->aperture_radius > 0.0f) {          /* thin lens: the library's map */
        *jac = camera_pdf_dir_w(c, p_lens, d) * W * H;
        return camera_film_pos(c, p_lens, d, film) && *jac > 0.0f;
    }
    float3 dl = (float3)(dot(d, garr3(c->axis_x)), dot(d, garr3(c->axis_y)), dot(d, garr3(c->axis_z)));
    if (!(dl.z > 0.0f)) return 0;
    float x = dl.x / dl.z, y = dl.y / dl.z;
    *film = (float2)(0.5f * W * (1.0f - x / c->tan_half_x), 0.5f * H * (1.0f - y / c->tan_half_y));
    float ct = dl.z / length(dl);
    *jac = W * H / (4.0f * c->tan_half_x * c->tan_half_y * ct * ct * ct);
    return film->x >= 0.0f && film->x < W && film->y >= 0.0f && film->y < H;
}

/* Can a connection (an edge not made by tracing a sampled direction) end at v? Not at a
 * delta event, not on a material made of delta lobes only. */
MLT_INLINE int bal_conn(const SceneData* sc, const PathVertex* v)
{
    if (v->delta) return 0;
    return v->type != VTX_SURFACE || !bsdf_is_delta(&sc->materials[v->material]);
}

/* Does surface vertex v reflect (both neighbours on the side of ng)? */
MLT_INLINE int bal_reflects(const PathVertex* z, int i)
{
    return (dot(bal_dir(&z[i], &z[i - 1]), z[i].ng) > 0.0f) == (dot(bal_dir(&z[i], &z[i + 1]), z[i].ng) > 0.0f);
}

/* Solid-angle density of scattering at surface vertex v from w_from toward w_to (sampling
 * pdf; a delta event: the probability of picking the lobe that does it). */
MLT_INLINE float bal_scatter_pdf(const SceneData* sc, const PathVertex* v, float3 w_from, float3 w_to)
{
    if (v->type != VTX_SURFACE) return 0.0f;
    Frame fr = frame_from_normal(v->ns);
    float3 wi = frame_to_local(&fr, w_from), wo = frame_to_local(&fr, w_to);
    __global const Material* m = &sc->materials[v->material];
    if (v->delta) return bsdf_delta_pdf(sc, m, v->uv, wi, wo);
    float p;
    bsdf_eval(sc, m, v->uv, wi, wo, &p);
    return p;
}

/* Density (area measure; a pinhole's one lens point: probability 1) of generating z[i]
 * from the camera side, given z[i - 1], z[i - 2]: the lens point, a film point uniform over
 * the W x H film, a BSDF sample (radiance transport). */
MLT_INLINE float bal_pc(const SceneData* sc, const PathVertex* z, int i)
{
    __global const Camera* cam = sc->cam;
    if (i == 0) return cam->aperture_radius > 0.0f ? 1.0f / (BAL_PI * cam->aperture_radius * cam->aperture_radius) : 1.0f;
    if (i == 1) {
        float2 film;
        float jac;
        if (!bal_film(cam, z[0].p, bal_dir(&z[0], &z[1]), &film, &jac)) return 0.0f;
        return jac / ((float)cam->width * (float)cam->height) * bal_g(&z[0], &z[1]);
    }
    return bal_scatter_pdf(sc, &z[i - 1], bal_dir(&z[i - 1], &z[i - 2]), bal_dir(&z[i - 1], &z[i])) * bal_g(&z[i - 1], &z[i]);
}

/* The same from the light side, given z[i + 1], z[i + 2]: the emitter's point (light
 * selection and area), its emitted direction (cosine about the emitting normal; a point
 * light: uniform), a BSDF sample (importance transport: the same lobe probabilities). */
MLT_INLINE float bal_pl(const SceneData* sc, float4 world, float time, const PathVertex* z, int n, int i)
{
    if (i == 0) return 0.0f;                          /* no light subpath hits the lens */
    if (i == n - 1) return light_pdf_origin(sc, z[i].light, z[i].ng, time);
    const PathVertex* v = &z[i + 1];
    if (i == n - 2) {
        if (v->infinite) return vertex_pdf_light(sc, world, v, &z[i]);
        float3 w = bal_dir(v, &z[i]);
        float pw = sc->lights[v->light].type == MLT_LIGHT_POINT ? 1.0f / (4.0f * BAL_PI)
                 : fmax(dot(v->ng, w), 0.0f) / BAL_PI;
        return pw * bal_g(v, &z[i]);
    }
    float p = bal_scatter_pdf(sc, v, bal_dir(v, &z[i + 2]), bal_dir(v, &z[i])) * bal_g(v, &z[i]);
    /* a refraction sampled from the light side is a delta in the light side's directions; f
     * (radiance transport) is in the camera side's: (eta_c / eta_l)^2 maps one to the other,
     * eta_l / eta_c the relative IOR the lobe crosses from the camera side (BsdfSample.eta:
     * 1 for a thin sheet or a mask's pass-through) */
    if (v->delta && !bal_reflects(z, i + 1)) {
        Frame fr = frame_from_normal(v->ns);
        BsdfSample bs = bsdf_delta_lobe(sc, &sc->materials[v->material], v->uv, frame_to_local(&fr, bal_dir(v, &z[i])),
                                        frame_to_local(&fr, bal_dir(v, &z[i + 2])));
        if (bs.pdf_w > 0.0f) p /= bs.eta * bs.eta;
    }
    return p;
}

MLT_INLINE float bal_log(float x) { return x > 0.0f ? log(x) : PATH_SPACE_NEG_INF; }

/* -------------------------------------------------------------- bidirectional mutation */
/* Deleting vertices [a, b) of an n-vertex path removes the edges (i, i + 1) with
 * i in [a - 1, b - 1] and 0 <= i <= n - 2; q(kd) = 1/4, 1/2, 2^-kd (kd >= 3) edges, 0 for none. */
MLT_INLINE int bal_edges(int a, int b, int n) { return max(0, min(b - 1, n - 2) - max(a - 1, 0) + 1); }
MLT_INLINE float bal_q(int kd) { return kd == 0 ? 0.0f : kd == 1 ? 0.25f : kd == 2 ? 0.5f : pown(0.5f, kd); }

MLT_INLINE float bal_p_del(int a, int b, int n)
{
    float z = 0.0f;
    for (int i = 0; i <= n; ++i)
        for (int k = i; k <= n; ++k) z += bal_q(bal_edges(i, k, n));
    return bal_q(bal_edges(a, b, n)) / z;
}

/* m new vertices where d were deleted at a: d - 1, d, d + 1 with weights 1/4, 1/2, 1/4 (an
 * edge alone, d = 0: one new vertex), only lengths 3 .. max_v, never an empty lens end. */
MLT_INLINE float bal_add_w(int a, int d, int m, int n, int max_v)
{
    int ny = n - d + m;
    if (m < 0 || ny < 3 || ny > max_v || (a == 0 && m == 0)) return 0.0f;
    if (d == 0) return m == 1 ? 1.0f : 0.0f;
    return m == d ? 0.5f : (m == d - 1 || m == d + 1) ? 0.25f : 0.0f;
}

MLT_INLINE float bal_p_add(int a, int d, int m, int n, int max_v)
{
    float z = bal_add_w(a, d, d - 1, n, max_v) + bal_add_w(a, d, d, n, max_v) + bal_add_w(a, d, d + 1, n, max_v);
    return z > 0.0f ? bal_add_w(a, d, m, n, max_v) / z : 0.0f;
}

/* log T(x -> y) of the bidirectional mutation that deletes x's [a, b) and makes y's
 * [a, a + m): p_bidir p_del p_add sum over the splits c (camera side makes [a, a + c),
 * light side [a + c, a + m), uniform over the c that a chain could draw: c >= 1 when the
 * lens point is new) of the product of the generating densities, the connection edge
 * (a + c - 1, a + c) (when it is not the end) needing connectible ends. The time is
 * uniform on [0, 1) when every vertex is new (density 1). */
MLT_INLINE float bal_bidir_log_T(const SceneData* sc, float4 world, float time, const PathVertex* y, int ny, int nx,
                                 int a, int b, int m, int max_v, float p_kind, float* log_pdel_padd)
{
    int d = b - a;
    float lp = bal_log(bal_p_del(a, b, nx)) + bal_log(bal_p_add(a, d, m, nx, max_v));
    *log_pdel_padd = lp;
    if (lp == PATH_SPACE_NEG_INF) return PATH_SPACE_NEG_INF;
    int c_lo = a == 0;
    float sum = 0.0f, mx = PATH_SPACE_NEG_INF, terms[PATH_SPACE_MAX_V + 2];
    for (int c = c_lo; c <= m; ++c) {
        terms[c] = PATH_SPACE_NEG_INF;
        int e2 = a + c;
        if (e2 < ny && (!bal_conn(sc, &y[e2 - 1]) || !bal_conn(sc, &y[e2]))) continue;
        float t = 0.0f;
        for (int i = a; i < a + c; ++i) t += bal_log(bal_pc(sc, y, i));
        for (int i = a + c; i < a + m; ++i) t += bal_log(bal_pl(sc, world, time, y, ny, i));
        terms[c] = t;
        mx = fmax(mx, t);
    }
    if (mx == PATH_SPACE_NEG_INF) return PATH_SPACE_NEG_INF;
    for (int c = c_lo; c <= m; ++c)
        if (terms[c] > PATH_SPACE_NEG_INF) sum += exp(terms[c] - mx);
    return bal_log(p_kind) + lp + mx + log(sum / (float)(m + 1 - c_lo));
}

/* The turn angle of a ray traced from vertex `from` along an unknown direction that hit
 * `hit`, against w: the ray's origin is ray_offset's (its side told by the hit). */
MLT_INLINE float3 bal_ray_origin(const PathVertex* from, const PathVertex* hit)
{
    return from->on_surface ? ray_offset(from->p, from->ng, hit->p - from->p) : from->p;
}

MLT_INLINE float bal_ray_angle(const PathVertex* from, const PathVertex* hit, float3 w)
{
    return bal_angle(w, normalize(hit->p - bal_ray_origin(from, hit)));
}

/* A perturbation's centre at vertex a toward b: the direction between the vertices (what
 * path_space_mutations.h turns now), or (off) the one from the origin a ray leaving a starts at. */
MLT_INLINE float3 bal_centre(const PathVertex* a, const PathVertex* b, int off)
{
    return off ? normalize(b->p - bal_ray_origin(a, b)) : bal_dir(a, b);
}

/* -------------------------------------------------------------- lens perturbation */
/* The chains a lens perturbation of z retraces: ends[0] = the first non-delta vertex after
 * the lens; while the vertex after an end is specular, the next chain's end (the next
 * non-delta vertex, or the emitter). Sets *recon when the last end is reconnected to the
 * vertex after it. Returns the number of chains, 0 when the perturbation does not apply
 * (a chain end other than the emitter, or the vertex reconnected to, not connectible). */
MLT_INLINE int bal_lens_chains(const SceneData* sc, const PathVertex* z, int n, int* ends, int* recon)
{
    int j = 1, k = 0;
    while (j < n - 1 && z[j].delta) ++j;
    *recon = 0;
    for (;;) {
        if (j < n - 1 && !bal_conn(sc, &z[j])) return 0;
        ends[k++] = j;
        if (j == n - 1) return k;
        if (!z[j + 1].delta) {
            if (!bal_conn(sc, &z[j + 1])) return 0;
            *recon = 1;
            return k;
        }
        int j2 = j + 1;
        while (j2 < n - 1 && z[j2].delta) ++j2;
        j = j2;
    }
}

/* log T(x -> y) of the lens perturbation, and (through *r, *theta0) the film distance and
 * the first turn angle; *why: a bit per reason T is 0. Chains of x and y must be the same
 * (same ends, the same lobe at every specular vertex, the vertices after the last chain
 * kept), the film points both on the film and r in [r1, r2], every turn angle in [t1, t2]
 * (relative slack 1e-3 for r, 1e-2 for theta: both are measured from the vertices, theta
 * to ~4e-3 relative at 1e-4 rad, the hit points' round-off). T = p_lens
 * p_film(r) |d film / d omega| G(y0, y1) prod G over the retraced edges prod q(theta). */
MLT_INLINE float bal_lens_log_T(const SceneData* sc, const PathVertex* x, const PathVertex* y, int n, float p_kind,
                                float r1, float r2, float t1, float t2, const PathVertex* made,
                                const PathVertex* from, int off, int range, float* r_out, float* theta0, int* nturn,
                                uint* why)
{
    int ex[PATH_SPACE_MAX_V], ey[PATH_SPACE_MAX_V], rx, ry;
    int kx = bal_lens_chains(sc, x, n, ex, &rx), ky = bal_lens_chains(sc, y, n, ey, &ry);
    *why = 0u; *r_out = -1.0f; *theta0 = -1.0f; *nturn = 0;
    if (kx == 0) { *why |= 1u; return PATH_SPACE_NEG_INF; }
    if (ky != kx || ry != rx) *why |= 2u;
    else for (int k = 0; k < kx; ++k) if (ex[k] != ey[k]) *why |= 2u;
    int J = ex[kx - 1];
    if (!bal_same(&x[0], &y[0])) *why |= 2u;
    for (int i = 1; i <= J; ++i) {
        if (i < n - 1 && x[i].delta != y[i].delta) *why |= 2u;
        if (i < n - 1 && x[i].delta && bal_reflects(x, i) != bal_reflects(y, i)) *why |= 4u;
    }
    for (int i = J + 1; i < n; ++i) if (!bal_same(&x[i], &y[i])) *why |= 2u;
    __global const Camera* cam = sc->cam;
    float2 fx, fy;
    float jx, jy;
    if (!bal_film(cam, x[0].p, bal_dir(&x[0], &x[1]), &fx, &jx) || !bal_film(cam, y[0].p, bal_dir(&y[0], &y[1]), &fy, &jy))
        *why |= 8u;
    float r = length(fy - fx);
    *r_out = r;
    if (!(r >= r1 * (1.0f - 1e-3f) && r <= r2 * (1.0f + 1e-3f))) *why |= 16u;
    float lt = bal_log(p_kind) - log(2.0f * BAL_PI * r * r * log(r2 / r1)) + log(jy) + bal_log(bal_g(&y[0], &y[1]));
    for (int i = 2; i <= J; ++i) lt += bal_log(bal_g(&y[i - 1], &y[i]));
    for (int k = 0; k + 1 < kx; ++k) {          /* the turns at the chain ends but the last */
        int j = ex[k];
        float th = bal_ray_angle(&made[j], &made[j + 1], bal_centre(&from[j], &from[j + 1], off));
        if (k == 0) *theta0 = th;
        if (range && !(th >= t1 * (1.0f - 1e-2f) && th <= t2 * (1.0f + 1e-2f))) *why |= 32u;
        lt -= log(2.0f * BAL_PI * th * sin(th) * log(t2 / t1));
        ++*nturn;
    }
    return *why ? PATH_SPACE_NEG_INF : lt;
}

/* -------------------------------------------------------------- caustic perturbation */
/* j of a caustic path E D S+ (D | L): z[1] connectible and not specular, z[2 .. j) specular,
 * z[j] the first vertex after them that is not (and not at infinity); 0 if z is none. */
MLT_INLINE int bal_caustic_j(const SceneData* sc, const PathVertex* z, int n)
{
    if (n < 4 || !bal_conn(sc, &z[1]) || !z[2].delta) return 0;
    int j = 2;
    while (j < n - 1 && z[j].delta) ++j;
    return z[j].delta || z[j].infinite ? 0 : j;
}

/* log T(x -> y): p_caustic q(theta) prod_{i=1}^{j-1} G(z_{i+1} -> z_i) at y, theta the angle at
 * x_j between the directions toward x_{j-1} and y_{j-1}; both caustic paths with the same
 * j and lobes, [j, n) kept, the lens point kept. */
MLT_INLINE float bal_caustic_log_T(const SceneData* sc, const PathVertex* x, const PathVertex* y, int n, float p_kind,
                                   float t1, float t2, const PathVertex* made, const PathVertex* from, int off,
                                   int range, float* theta, uint* why)
{
    int j = bal_caustic_j(sc, x, n), jy = bal_caustic_j(sc, y, n);
    *why = 0u; *theta = -1.0f;
    if (j == 0) { *why |= 1u; return PATH_SPACE_NEG_INF; }
    if (jy != j) *why |= 2u;
    if (!bal_same(&x[0], &y[0])) *why |= 2u;
    for (int i = j; i < n; ++i) if (!bal_same(&x[i], &y[i])) *why |= 2u;
    for (int i = 2; i < j; ++i)
        if (x[i].delta != y[i].delta || bal_reflects(x, i) != bal_reflects(y, i)) *why |= 4u;
    float th = bal_ray_angle(&made[j], &made[j - 1], bal_centre(&from[j], &from[j - 1], off));
    *theta = th;
    if (range && !(th >= t1 * (1.0f - 1e-2f) && th <= t2 * (1.0f + 1e-2f))) *why |= 32u;
    float lt = bal_log(p_kind) - log(2.0f * BAL_PI * th * sin(th) * log(t2 / t1));
    for (int i = 1; i < j; ++i) lt += bal_log(bal_g(&y[i + 1], &y[i]));
    return *why ? PATH_SPACE_NEG_INF : lt;
}

/* -------------------------------------------------------------- the kinds' selection */
/* The probability that a chain at z picks kind k (path_space_mutations.h's design: among the kinds that
 * apply, in proportion to their p): the lens perturbation applies where the first
 * non-delta vertex after the lens is connectible or the emitter, and its chains do not end
 * at an emitter no ray can hit (a point, spot or directional light), the caustic one where
 * bal_caustic_j finds a chain, the bidirectional mutation always. */
MLT_INLINE float bal_kind_p(const SceneData* sc, const PathVertex* z, int n, uint k, float p_lens, float p_caustic)
{
    int j = 1;
    while (j < n - 1 && z[j].delta) ++j;
    int ends[PATH_SPACE_MAX_V], recon;
    int to_emitter = bal_lens_chains(sc, z, n, ends, &recon) > 0 && !recon;
    int hittable = z[n - 1].on_surface || (z[n - 1].infinite && !light_is_delta_dir(sc, &z[n - 1]));
    float pl = (j == n - 1 || bal_conn(sc, &z[j])) && (!to_emitter || hittable) ? p_lens : 0.0f;
    float pc = bal_caustic_j(sc, z, n) ? p_caustic : 0.0f;
    float pb = fmax(1.0f - p_lens - p_caustic, 0.0f);
    float p = k == PATH_SPACE_KIND_LENS ? pl : k == PATH_SPACE_KIND_CAUSTIC ? pc : pb;
    return pb + pl + pc > 0.0f ? p / (pb + pl + pc) : 0.0f;
}

/* -------------------------------------------------------------- the kernel */
__kernel MLT_KERNEL_HINT void path_space_balance_test(MLT_KARGS_path_space_balance_test)
{
    PATH_SPACE_TEST_PROLOGUE(BAL_NOUT)
    int max_v = min((int)max_vertices, (int)PATH_SPACE_MAX_V);
    for (int i = 0; i < nx; ++i) y[i] = x[i];       /* so a partly made proposal shows what it drew */

    /* ---- the proposal, as path_space_run makes it */
    int ny, j;
    int4 desc;
    float time_y;
    int made = path_space_propose(&sc, world, time, x, nx, film_x, kind, max_v, lens_r1, lens_r2, caustic_t1, caustic_t2,
                                  key, chain, it, y, &ny, &desc, &j, &time_y);
    o[11] = (float)desc.x; o[12] = (float)desc.y; o[13] = (float)desc.z; o[14] = (float)desc.w;
    o[15] = (float)j;

    /* ---- the raw draws (Monte Carlo checks), also of proposals that failed later */
    o[19] = -1.0f; o[24] = -1.0f;
    if (kind == PATH_SPACE_KIND_LENS && !bal_same(&y[1], &x[1])) {
        float2 f1;
        float jac;
        o[19] = bal_film(sc.cam, y[0].p, bal_dir(&y[0], &y[1]), &f1, &jac) ? length(f1 - film_x) : -2.0f;
    }
    if (kind == PATH_SPACE_KIND_CAUSTIC && j >= 3 && bal_caustic_j(&sc, x, nx) == j && !bal_same(&y[j - 1], &x[j - 1])) {
        o[19] = bal_ray_angle(&x[j], &y[j - 1], bal_centre(&x[j], &x[j - 1], 0));
        o[16] = bal_ray_angle(&x[j], &y[j - 1], bal_centre(&x[j], &x[j - 1], 1));    /* centre from the ray origin */
    }
    if (kind == PATH_SPACE_KIND_LENS) {                   /* the first turn: y[j1] retraced, the turned ray hit */
        int ends[PATH_SPACE_MAX_V], recon;
        int k = bal_lens_chains(&sc, x, nx, ends, &recon);
        int j1 = ends[0];
        if (k >= 2 && !bal_same(&y[j1], &x[j1]) && !bal_same(&y[j1 + 1], &x[j1 + 1])) {
            o[24] = bal_ray_angle(&y[j1], &y[j1 + 1], bal_centre(&x[j1], &x[j1 + 1], 0));
            o[17] = bal_ray_angle(&y[j1], &y[j1 + 1], bal_centre(&x[j1], &x[j1 + 1], 1));
        }
    }
    /* what the sampler drew (its own formulas: a check of the measurements above) */
    o[32] = kind == PATH_SPACE_KIND_CAUSTIC ? caustic_t2 * exp(-log(caustic_t2 / caustic_t1) * PATH_SPACE_U(PATH_SPACE_DIM_PERTURB_R))
          : caustic_t2 * exp(-log(caustic_t2 / caustic_t1) * PATH_SPACE_UV(1, 0));
    o[33] = lens_r2 * exp(-log(lens_r2 / lens_r1) * PATH_SPACE_U(PATH_SPACE_DIM_PERTURB_R));
    if (!made) return;
    o[0] = 1.0f;
    o[2] = (float)ny;
    float log_Iy = path_space_eval(&sc, world, short_edge, time_y, y, ny, &fy, &film_y, pcy, ply) ? logrgb_log_I(&fy)
                                                                                               : PATH_SPACE_NEG_INF;
    o[4] = log_Iy;
    if (log_Iy == PATH_SPACE_NEG_INF) return;
    o[0] = 2.0f;

    /* ---- path_space_run's ratio, forward and (a chain at y proposing x) reverse */
    float log_t, log_t_rev;
    int4 rdesc = (int4)(desc.x, desc.x + desc.z, desc.y - desc.x, -desc.w);   /* bidir: y -> x */
    log_t = path_space_proposal_log_t(&sc, kind, x, nx, pcx, plx, y, ny, pcy, ply, desc, j, max_v);
    log_t_rev = path_space_proposal_log_t(&sc, kind, y, ny, pcy, ply, x, nx, pcx, plx, rdesc, j, max_v);
    float sel = log(path_space_kind_norm(path_space_kinds_applying(&sc, x, nx), p_lens, p_caustic))
              - log(path_space_kind_norm(path_space_kinds_applying(&sc, y, ny), p_lens, p_caustic));
    log_t += sel;                                    /* path_space_run's selection term */
    log_t_rev -= sel;
    o[5] = log_t; o[6] = log_t_rev;
    o[7] = log_Iy - log_Ix + log_t;
    o[8] = log_Ix - log_Iy + log_t_rev;

    /* ---- the absolute densities, from the pair */
    uint why_f = 0u, why_r = 0u;
    float lT_f = PATH_SPACE_NEG_INF, lT_r = PATH_SPACE_NEG_INF;
    if (kind == PATH_SPACE_KIND_BIDIR) {
        /* the description from the pair: the kept prefix and suffix (bitwise copies) */
        int pre = 0, suf = 0;
        while (pre < min(nx, ny) && bal_same(&x[pre], &y[pre])) ++pre;
        while (suf < min(nx, ny) - pre && bal_same(&x[nx - 1 - suf], &y[ny - 1 - suf])) ++suf;
        if (pre == nx && nx == ny) { o[0] = 3.0f; return; }          /* y = x (a pinhole's lens point anew) */
        o[16] = (float)pre; o[17] = (float)(nx - suf); o[18] = (float)(ny - suf - pre);
        /* The pair fixes the description up to new vertices that came out the same as the
         * old: a pinhole's lens point, a vertex reached through a delta event at a kept
         * vertex. Then several descriptions make y (pinhole: (0, b, m) and (1, b, m - 1)),
         * each with its own reverse, and balance holds for each: the one drawn is checked,
         * after checking that it fits the pair (kept vertices copied; a new vertex equal
         * to the old only where it is made deterministically). */
        int a = desc.x, b = desc.y, m = desc.z;
        int pin = sc.cam->aperture_radius == 0.0f;
        if (a > pre || nx - b > suf || ny - m - a != nx - b) why_f |= 2u;
        /* a point light's vertex made anew is the old one too (its one position) */
        int pt = y[ny - 1].type == VTX_LIGHT && !y[ny - 1].on_surface && !y[ny - 1].infinite;
        for (int i = a; i < min(pre, a + m); ++i)
            if (!(i == 0 && pin) && !(i == ny - 1 && pt) && !(i > 0 && y[i - 1].delta) && !(i + 1 < ny && y[i + 1].delta))
                why_f |= 2u;
        for (int k = nx - b; k < suf; ++k) {
            int i = ny - 1 - k;
            if (i >= a && i < a + m && !(i == 0 && pin) && !(i == ny - 1 && pt) && !(i > 0 && y[i - 1].delta)
                && !(i + 1 < ny && y[i + 1].delta))
                why_f |= 2u;
        }
        o[34] = (float)(pre > a || suf > nx - b);                         /* ambiguous */
        float lpf, lpr;
        lT_f = bal_bidir_log_T(&sc, world, time_y, y, ny, nx, a, b, m, max_v,
                               bal_kind_p(&sc, x, nx, kind, p_lens, p_caustic), &lpf);
        lT_r = bal_bidir_log_T(&sc, world, time, x, nx, ny, a, a + m, b - a, max_v,
                               bal_kind_p(&sc, y, ny, kind, p_lens, p_caustic), &lpr);
        o[25] = lpf; o[26] = lpr;
    } else {
        /* The turn angles three ways (var). 0, symmetric (o[27], o[28]): both T with the angle
         * x drew, the perturbation as designed (its range limits are checked as traced only).
         * 1, as traced (o[9], o[10]): T(x -> y) with the angle x drew (between its centre, the
         * direction between x's vertices as path_space_mutations.h takes it, and the ray traced from
         * ray_offset's origin to y's vertex), T(y -> x) with the angle y would have to draw
         * (its centre from y's vertices, the ray to x's vertex). 2, as traced with the centre
         * from the ray origin (o[35], o[36]): the same for a sampler that centres its turn on
         * the direction from ray_offset's origin to the old vertex. */
        float p_kx = bal_kind_p(&sc, x, nx, kind, p_lens, p_caustic), p_ky = bal_kind_p(&sc, y, ny, kind, p_lens, p_caustic);
        for (int var = 0; var < 3; ++var) {
            const PathVertex* rm = var ? x : y;
            const PathVertex* rf = var ? y : x;
            int off = var == 2;
            float r_f, r_r, th_f, th_r;
            int nt_f, nt_r;
            uint wf, wr;
            float lf, lr;
            if (kind == PATH_SPACE_KIND_LENS) {
                lf = bal_lens_log_T(&sc, x, y, nx, p_kx, lens_r1, lens_r2, caustic_t1, caustic_t2, y, x, off, var, &r_f,
                                    &th_f, &nt_f, &wf);
                lr = bal_lens_log_T(&sc, y, x, nx, p_ky, lens_r1, lens_r2, caustic_t1, caustic_t2, rm, rf, off, var, &r_r,
                                    &th_r, &nt_r, &wr);
                o[18] = r_f; o[23] = (float)nt_f;
            } else {
                lf = bal_caustic_log_T(&sc, x, y, nx, p_kx, caustic_t1, caustic_t2, y, x, off, var, &th_f, &wf);
                lr = bal_caustic_log_T(&sc, y, x, nx, p_ky, caustic_t1, caustic_t2, rm, rf, off, var, &th_r, &wr);
            }
            if (var == 1) { lT_f = lf; lT_r = lr; why_f = wf; why_r = wr; o[25] = th_f; o[26] = th_r; }
            else if (var == 0) { o[27] = lf; o[28] = lr; o[29] = (float)(wf | (wr << 8)); o[30] = th_f; o[31] = th_r; }
            else { o[35] = lf; o[36] = lr; o[37] = (float)(wf | (wr << 8)); o[38] = th_f; o[39] = th_r; }
        }
    }
    o[9] = lT_f; o[10] = lT_r;
    o[22] = (float)(why_f | (why_r << 8));
}
