/* Specular manifolds (Jakob and Marschner 2012, sec. 4-5; Hanika et al. 2015): a chain of
 * smooth interfaces x_1 .. x_k between a fixed non-delta vertex x_0 and a fixed point x_{k+1}
 * (on a light), walked by Newton's method to the path on which every x_i satisfies its
 * generalised half-vector constraint, and the generalised geometry term of that path.
 *
 * Constraint at x_i: h = eta_a w_a + eta_b w_b (w_a, w_b unit directions toward x_{i-1} and
 * x_{i+1}, eta_a, eta_b the IORs of the media they lie in; eta_a = eta_b for a reflection)
 * must be parallel to the shading normal n_i: c_i = (h x n_i) in the shading frame (s_i, t_i)
 * = 0. The zero set is Snell's law (refraction) or the mirror law; a per-vertex invertible
 * map of c_i (here: the turn by 90 degrees) leaves the zeros and dx_1/dx_{k+1} there unchanged.
 * Vertices move in the geometric tangent plane (orthonormal u_i, v_i around n_g, so that
 * du dv is the area measure); dc_i/dx_j is the 2x2 block of the block-tridiagonal derivative
 * (A_i: j = i-1, B_i: j = i, C_i: j = i+1), with the shading normal's change along the
 * surface (dn/du, dn/dv: spheres 1/r, meshes from the vertex normals) in B_i.
 *
 * Newton step: solve M d = -c (block Thomas algorithm), move x_i by beta d_i in its tangent
 * plane, project the chain back onto the surfaces by tracing x_0 -> x_1' -> ... (each hit must
 * be on an interface of the same material, reached from the same side), accept when it
 * projects and |c| decreases (beta = min(1, 2 beta)), else halve beta; fail when beta falls
 * below beta_min (MF_BETA_MIN; next-event estimation: MF_NEE_BETA_MIN), after MF_MAX_ITER
 * steps, or on a singular M.
 *
 * Geometry term: with x_0 fixed, dx_1/dx_{k+1} = -(M^-1)_{1k} C_k, and the solid angle at x_0
 * per unit area at x_{k+1}: J = |n_g1 . w_01| / |x_1 - x_0|^2 |det dx_1/dx_{k+1}| (for k = 0
 * this would be the usual cos / r^2).
 * Requires the scene, ray, BVH, surface and BSDF headers. No recursion, fixed-size arrays. */
#ifndef MLT_MANIFOLD_H
#define MLT_MANIFOLD_H

/* MLT_MANIFOLD_MAX (chain vertices at most): common/constants.h */
#define MF_MAX_ITER 16
#define MF_TOL 2e-5f          /* max |c_i| at convergence (|c_i| ~ eta sin(angle)) */
#define MF_BETA_MIN 1e-2f
#ifndef MF_NEE_BETA_MIN       /* (tests/unit/test_manifold.py builds it at MF_BETA_MIN to compare) */
#define MF_NEE_BETA_MIN 0.3f  /* next-event estimation's solves: one halving per step at most */
#endif
#define MF_SEED_LIFT 0.1f     /* a lifted seed's first ray: its rise per unit along the tangent plane */
#define MF_SEED_LIFT_BELOW 0.5f  /* lifted only where y lies less than this sine below x0's tangent plane */
#define MF_SAME_TOL 1e-3f     /* vertices within this fraction of their edge: the same chain */

typedef struct {
    float3 p, ng, ns;
    float3 u, v;          /* geometric tangent frame (position coordinates) */
    float3 dn_u, dn_v;    /* d ns along u and v */
    float2 uv;
    uint material, prim;
    float eta_a, eta_b;   /* IOR on the side toward x_{i-1}, toward x_{i+1} */
} MfVertex;

typedef struct {
    int k;                          /* chain vertices (0: no chain) */
    MfVertex v[MLT_MANIFOLD_MAX];
} MfChain;

/* Is p not the path vertex q (a: the vertex before q): farther from q than MF_SAME_TOL of
 * the edge's length |q - a|? */
MLT_INLINE int mf_off_edge(float3 p, float3 q, float3 a)
{
    return mlt_length(p - q) > MF_SAME_TOL * mlt_length(q - a);
}

/* Is the solver's chain ch the chain p[0 .. k) of a path from x0: k vertices, none off its
 * edge (mf_off_edge; from the vertex before it, x0 for the first) of p's? */
MLT_INLINE int mf_chain_is(const MfChain* ch, float3 x0, const float3* p, int k)
{
    if (ch->k != k) return 0;
    for (int i = 0; i < k; ++i)
        if (mf_off_edge(ch->v[i].p, p[i], i > 0 ? p[i - 1] : x0)) return 0;
    return 1;
}

/* 2x2 matrices as float4 (a, b; c, d) = (x, y, z, w) */
MLT_INLINE float mf_det(float4 m) { return m.x * m.w - m.y * m.z; }
MLT_INLINE float4 mf_mul(float4 a, float4 b)
{
    return (float4)(a.x * b.x + a.y * b.z, a.x * b.y + a.y * b.w, a.z * b.x + a.w * b.z, a.z * b.y + a.w * b.w);
}
MLT_INLINE float2 mf_mulv(float4 a, float2 x) { return (float2)(a.x * x.x + a.y * x.y, a.z * x.x + a.w * x.y); }
MLT_INLINE int mf_inv(float4 m, float4* out)
{
    float d = mf_det(m);
    if (!(mlt_fabs(d) > 1e-20f) || !mlt_isfinite(d)) return 0;
    float r = 1.0f / d;
    *out = (float4)(m.w * r, -m.y * r, -m.z * r, m.x * r);
    return 1;
}

/* (I - w w^T) q / len: the change of unit direction w (length len) as its far end moves by q */
MLT_INLINE float3 mf_dir_change(float3 w, float3 q, float len) { return (q - w * mlt_dot(w, q)) / len; }

/* the 2x2 block of c's change: the changes of h x n along the two tangent motions, in (s, t) */
MLT_INLINE float4 mf_block(const Frame* f, float3 du, float3 dv)
{
    return (float4)(mlt_dot(du, f->s), mlt_dot(dv, f->s), mlt_dot(du, f->t), mlt_dot(dv, f->t));
}

/* The manifold data of a surface point: tangent frame, normal derivatives, material. */
MLT_INLINE MfVertex mf_vertex(const SceneData* sc, const Surface* s, float time)
{
    MfVertex mv;
    mv.p = s->p; mv.ng = s->ng; mv.ns = s->ns; mv.uv = s->uv; mv.material = s->material; mv.prim = s->prim;
    Frame fg = frame_from_normal(s->ng);
    mv.u = fg.s; mv.v = fg.t;
    mv.dn_u = (float3)(0.0f); mv.dn_v = (float3)(0.0f);
    mv.eta_a = 1.0f; mv.eta_b = 1.0f;
    if (s->prim >= sc->n_tris) {
        __global const Sphere* sp = &sc->spheres[s->prim - sc->n_tris];
        float k = ((sp->flags & MLT_SPHERE_FLIP) ? -1.0f : 1.0f) / sp->radius;
        mv.dn_u = mv.u * k; mv.dn_v = mv.v * k;
    } else if (sc->tri_info[s->prim].flags & MLT_TRI_HAS_NORMALS) {
        uint tri = s->prim;
        float3 p0, p1, p2;
        tri_vertices(sc, tri, time, &p0, &p1, &p2);
        uint i0 = sc->tri_vidx[3 * tri], i1 = sc->tri_vidx[3 * tri + 1], i2 = sc->tri_vidx[3 * tri + 2];
        float3 n0 = load3(sc->normals, i0), n1 = load3(sc->normals, i1), n2 = load3(sc->normals, i2);
        float3 e1 = p1 - p0, e2 = p2 - p0;
        /* barycentric motion (db1, db2) along a tangent t: Gram system of e1, e2 */
        float g11 = mlt_dot(e1, e1), g12 = mlt_dot(e1, e2), g22 = mlt_dot(e2, e2);
        float gd = g11 * g22 - g12 * g12;
        float3 b = s->p - p0;
        float b1 = (g22 * mlt_dot(e1, b) - g12 * mlt_dot(e2, b)) / gd;
        float b2 = (g11 * mlt_dot(e2, b) - g12 * mlt_dot(e1, b)) / gd;
        float3 nu = (1.0f - b1 - b2) * n0 + b1 * n1 + b2 * n2;
        float len = mlt_length(nu);
        if (gd > 0.0f && len > 0.0f) {
            float3 t2[2] = {mv.u, mv.v};
            float3 d[2];
            for (int j = 0; j < 2; ++j) {
                float d1 = (g22 * mlt_dot(e1, t2[j]) - g12 * mlt_dot(e2, t2[j])) / gd;
                float d2 = (g11 * mlt_dot(e2, t2[j]) - g12 * mlt_dot(e1, t2[j])) / gd;
                float3 dnu = (n1 - n0) * d1 + (n2 - n0) * d2;
                d[j] = (dnu - s->ns * mlt_dot(s->ns, dnu)) / len;
            }
            mv.dn_u = d[0]; mv.dn_v = d[1];
        }
    }
    return mv;
}

/* Constraint c_i (2) and its blocks at chain vertex x (between a and b, whose tangent frames
 * are (au, av) and (bu, bv)). c = ((h x n) . s, (h x n) . t) with (s, t) the shading frame
 * at x, held fixed: h x n is tangent, so this is h's tangent part turned by 90 degrees, and
 * its derivative needs no frame derivative: d(h x n) = dh x n + h x dn. */
MLT_INLINE float2 mf_constraint(const MfVertex* x, float3 a, float3 b, float3 au, float3 av, float3 bu, float3 bv,
                                float4* A, float4* B, float4* C)
{
    float3 da = a - x->p, db = b - x->p;
    float la = mlt_length(da), lb = mlt_length(db);
    float3 wa = da / la, wb = db / lb;
    float ea = x->eta_a, eb = x->eta_b;
    float3 h = ea * wa + eb * wb, n = x->ns;
    float3 hn = mlt_cross(h, n);
    Frame f = frame_from_normal(n);
    *A = mf_block(&f, mlt_cross(ea * mf_dir_change(wa, au, la), n), mlt_cross(ea * mf_dir_change(wa, av, la), n));
    *C = mf_block(&f, mlt_cross(eb * mf_dir_change(wb, bu, lb), n), mlt_cross(eb * mf_dir_change(wb, bv, lb), n));
    /* moving x by u moves both far ends by -u */
    float3 dhu = -(ea * mf_dir_change(wa, x->u, la) + eb * mf_dir_change(wb, x->u, lb));
    float3 dhv = -(ea * mf_dir_change(wa, x->v, la) + eb * mf_dir_change(wb, x->v, lb));
    *B = mf_block(&f, mlt_cross(dhu, n) + mlt_cross(h, x->dn_u), mlt_cross(dhv, n) + mlt_cross(h, x->dn_v));
    return (float2)(mlt_dot(hn, f.s), mlt_dot(hn, f.t));
}

/* Every constraint and block of the chain between x0 and y (tangent frame yu, yv); the
 * largest |c_i| (whose frames turn from step to step: the length is what they agree on). */
MLT_INLINE float mf_system(const MfChain* ch, float3 x0, float3 y, float3 yu, float3 yv,
                           float2* c, float4* A, float4* B, float4* C)
{
    float m = 0.0f;
    for (int i = 0; i < ch->k; ++i) {
        float3 a = i > 0 ? ch->v[i - 1].p : x0;
        float3 au = i > 0 ? ch->v[i - 1].u : (float3)(0.0f), av = i > 0 ? ch->v[i - 1].v : (float3)(0.0f);
        float3 b = i + 1 < ch->k ? ch->v[i + 1].p : y;
        float3 bu = i + 1 < ch->k ? ch->v[i + 1].u : yu, bv = i + 1 < ch->k ? ch->v[i + 1].v : yv;
        c[i] = mf_constraint(&ch->v[i], a, b, au, av, bu, bv, &A[i], &B[i], &C[i]);
        m = mlt_fmax(m, mlt_sqrt(c[i].x * c[i].x + c[i].y * c[i].y));
    }
    return m;
}

/* Solve the block-tridiagonal M x = r (A_i below, B_i on, C_i above the diagonal) in place
 * of r; 0 if a pivot block is singular. */
MLT_INLINE int mf_solve(int k, const float4* A, const float4* B, const float4* C, float2* r)
{
    float4 Binv[MLT_MANIFOLD_MAX];
    float4 Bp = B[0];
    if (!mf_inv(Bp, &Binv[0])) return 0;
    for (int i = 1; i < k; ++i) {
        float4 L = mf_mul(A[i], Binv[i - 1]);
        float4 Lc = mf_mul(L, C[i - 1]);
        Bp = B[i] - Lc;
        r[i] -= mf_mulv(L, r[i - 1]);
        if (!mf_inv(Bp, &Binv[i])) return 0;
    }
    r[k - 1] = mf_mulv(Binv[k - 1], r[k - 1]);
    for (int i = k - 2; i >= 0; --i) r[i] = mf_mulv(Binv[i], r[i] - mf_mulv(C[i], r[i + 1]));
    return 1;
}

/* The surface hit by a ray from `from` (normal ng_from) toward target, if it is an interface
 * of `material` entered from the side `side` (sign of the ray's -d . ns); 0 otherwise. A
 * sphere's vertex stays on its sphere: the ray meets that sphere alone (what may lie between
 * is checked once, on the solution: mf_clear); a mesh's vertex may move to any triangle. */
MLT_INLINE int mf_trace_to(const SceneData* sc, float3 from, float3 ng_from, float3 target, float time,
                           uint material, uint prim, float side, Surface* s)
{
    Ray r;
    r.o = ray_offset(from, ng_from, target - from);
    float3 d = target - r.o;       /* aimed from the offset origin: the hit lands at the target */
    float len = mlt_length(d);
    if (!(len > 0.0f)) return 0;
    r.d = d / len; r.tmin = 0.0f; r.tmax = MLT_INF; r.time = time;
    Hit h;
    if (prim >= sc->n_tris) {
        __global const Sphere* sp = &sc->spheres[prim - sc->n_tris];
        h.t = sphere_intersect(r.o, r.d, sphere_center(sp, time), sp->radius, 0.0f, MLT_INF);
        h.prim = h.t > 0.0f ? prim : NULL_INDEX;
        h.b1 = 0.0f; h.b2 = 0.0f;
    } else h = bvh_intersect(sc, &r, 0);
    if (h.prim == NULL_INDEX) return 0;
    *s = surface_at(sc, &r, &h);
    return s->material == material && -mlt_dot(r.d, s->ns) * side > 0.0f;
}

/* Whether the seed from x0 toward y is lifted: x0 reflects only, on the side n_lift (0: not
 * a reflecting vertex), and y lies on or below that side's tangent plane. */
MLT_INLINE int mf_seed_lifted(float3 x0, float3 n_lift, float3 y)
{
    float3 d = y - x0;
    float c = mlt_dot(n_lift, d);
    return mlt_dot(n_lift, n_lift) > 0.0f && !(c > 0.0f) && c > -MF_SEED_LIFT_BELOW * mlt_length(d);
}

/* The seed chain: the interfaces of smooth dielectrics the segment x0 -> y crosses (x0 has
 * geometric normal ng0), at most k_max of them; k = 0 if the segment is clear, -1 if it
 * meets anything else or more interfaces. r0, h0 (or 0): the segment's first ray, already
 * traced to its closest hit (next-event estimation's shadow ray). Lifted (mf_seed_lifted:
 * the segment would run into x0's own surface, while a refraction can bend light round it):
 * the first ray leaves along the segment's direction in the tangent plane raised by
 * MF_SEED_LIFT, and from its hit the seed goes straight to y. */
MLT_INLINE int mf_seed(const SceneData* sc, float3 x0, float3 ng0, float3 n_lift, float3 y, float time, int k_max,
                       const Ray* r0, const Hit* h0, MfChain* ch)
{
    ch->k = 0;
    float3 d = y - x0;
    float dist = mlt_length(d);
    if (!(dist > 0.0f)) return -1;
    d /= dist;
    int lifted = mf_seed_lifted(x0, n_lift, y);
    if (lifted) {
        float3 dt = d - n_lift * mlt_dot(n_lift, d);
        float lt = mlt_length(dt);
        if (!(lt > 1e-4f)) return -1;
        d = mlt_normalize(dt / lt + MF_SEED_LIFT * n_lift);
    }
    float3 o = x0, ng = ng0;
    for (;;) {
        Ray r;
        Hit h;
        if (r0 && ch->k == 0 && !lifted) {
            r = *r0; h = *h0; d = r.d;
        } else {
            if (lifted && ch->k > 0) d = mlt_normalize(y - o);
            r.d = d; r.o = ray_offset(o, ng, d); r.tmin = 0.0f; r.time = time;
            r.tmax = lifted && ch->k == 0 ? MLT_INF : shadow_tmax(o, d, mlt_length(y - o));
            h = bvh_intersect(sc, &r, 0);
        }
        if (h.prim == NULL_INDEX) return lifted && ch->k == 0 ? -1 : ch->k;
        Surface s = surface_at(sc, &r, &h);
        __global const Material* m = &sc->materials[s.material];
        if (m->type != MLT_BSDF_DIELECTRIC || ch->k >= k_max || m->ior == 1.0f) return -1;
        MfVertex mv = mf_vertex(sc, &s, time);
        int outside = -mlt_dot(d, s.ns) > 0.0f;      /* x_{i-1} lies outside */
        mv.eta_a = outside ? 1.0f : m->ior;
        mv.eta_b = outside ? m->ior : 1.0f;
        ch->v[ch->k++] = mv;
        o = s.p; ng = s.ng;
    }
}

/* Side of vertex i's previous neighbour (+1: along ns): the projection keeps it. */
MLT_INLINE float mf_side(const MfVertex* v) { return v->eta_a == 1.0f ? 1.0f : -1.0f; }

/* Newton's method on ch (seeded) between x0 (normal ng0) and y (tangents yu, yv), failing
 * when the step size falls below beta_min: 1 when every constraint is met to MF_TOL; ch then
 * holds the solution, *J its geometry term. */
MLT_INLINE int mf_newton_beta(const SceneData* sc, MfChain* ch, float3 x0, float3 ng0, float3 y, float3 yu,
                              float3 yv, float time, float beta_min, float* J)
{
    int k = ch->k;
    float2 c[MLT_MANIFOLD_MAX], d[MLT_MANIFOLD_MAX];
    float4 A[MLT_MANIFOLD_MAX], B[MLT_MANIFOLD_MAX], C[MLT_MANIFOLD_MAX];
    float err = mf_system(ch, x0, y, yu, yv, c, A, B, C);
    float beta = 1.0f;
    int ok = 0;
    for (int it = 0; it < MF_MAX_ITER; ++it) {
        if (err < MF_TOL) { ok = 1; break; }
        for (int i = 0; i < k; ++i) d[i] = -c[i];
        if (!mf_solve(k, A, B, C, d)) return 0;
        for (;;) {
            MfChain nc = *ch;
            int proj = 1;
            float3 from = x0, ng_from = ng0;
            for (int i = 0; i < k && proj; ++i) {
                const MfVertex* v = &ch->v[i];
                float3 target = v->p + beta * (d[i].x * v->u + d[i].y * v->v);
                Surface s;
                proj = mf_trace_to(sc, from, ng_from, target, time, v->material, v->prim, mf_side(v), &s);
                if (proj) {
                    MfVertex mv = mf_vertex(sc, &s, time);
                    mv.eta_a = v->eta_a; mv.eta_b = v->eta_b;
                    nc.v[i] = mv;
                    from = s.p; ng_from = s.ng;
                }
            }
            if (proj) {
                float2 c2[MLT_MANIFOLD_MAX];
                float4 A2[MLT_MANIFOLD_MAX], B2[MLT_MANIFOLD_MAX], C2[MLT_MANIFOLD_MAX];
                float e2 = mf_system(&nc, x0, y, yu, yv, c2, A2, B2, C2);
                if (e2 < err) {
                    *ch = nc;
                    err = e2;
                    for (int i = 0; i < k; ++i) { c[i] = c2[i]; A[i] = A2[i]; B[i] = B2[i]; C[i] = C2[i]; }
                    beta = mlt_fmin(1.0f, 2.0f * beta);
                    break;
                }
            }
            beta *= 0.5f;
            if (beta < beta_min) return 0;
        }
    }
    if (!ok && !(err < MF_TOL)) return 0;
    /* geometry term: the two columns of dx_1/dy = -(M^-1 [0 .. 0 C_k])_1 */
    float2 col0[MLT_MANIFOLD_MAX], col1[MLT_MANIFOLD_MAX];
    for (int i = 0; i < k; ++i) { col0[i] = (float2)(0.0f); col1[i] = (float2)(0.0f); }
    col0[k - 1] = (float2)(C[k - 1].x, C[k - 1].z);
    col1[k - 1] = (float2)(C[k - 1].y, C[k - 1].w);
    if (!mf_solve(k, A, B, C, col0) || !mf_solve(k, A, B, C, col1)) return 0;
    float det = col0[0].x * col1[0].y - col1[0].x * col0[0].y;
    float3 w = ch->v[0].p - x0;
    float d2 = mlt_dot(w, w);
    *J = mlt_fabs(mlt_dot(ch->v[0].ng, w)) * mlt_rsqrt(d2) / d2 * mlt_fabs(det);
    return mlt_isfinite(*J) && *J > 0.0f;
}

/* mf_newton_beta down to MF_BETA_MIN (manifold_walk.h's solves). */
MLT_INLINE int mf_newton(const SceneData* sc, MfChain* ch, float3 x0, float3 ng0, float3 y, float3 yu, float3 yv,
                         float time, float* J)
{
    return mf_newton_beta(sc, ch, x0, ng0, y, yu, yv, time, MF_BETA_MIN, J);
}

/* Whether the segment a (normal na) -> b meets nothing short of b (its length times shorten,
 * less the ray offsets). */
MLT_INLINE int mf_clear(const SceneData* sc, float3 a, float3 na, float3 b, float shorten, float time)
{
    float3 d = b - a;
    float dist = mlt_length(d);
    d /= dist;
    Ray r;
    r.d = d; r.o = ray_offset(a, na, d); r.tmin = 0.0f; r.time = time;
    r.tmax = shadow_tmax(a, d, dist) * shorten;
    return bvh_intersect(sc, &r, 1).prim == NULL_INDEX;
}

/* Seed and solve: the refraction chain (1 .. k_max interfaces) from x0 to y, checked as a
 * light path: every vertex refracts (its neighbours on opposite sides), the edges are
 * clear. 1 with ch, *J on success. n_lift, r0, h0: as mf_seed. The solve gives up when neither the
 * full nor the half Newton step reduces the error (MF_NEE_BETA_MIN): on glass-ball, where
 * 60% of the seeded solves fail, the smaller steps took 3/4 of the solver's traces and
 * found no solution the two steps miss (docs/manifold.md). */
MLT_INLINE int mf_connect_lift(const SceneData* sc, float3 x0, float3 ng0, float3 n_lift, float3 y, float3 ny,
                               float time, int k_max, const Ray* r0, const Hit* h0, MfChain* ch, float* J)
{
    if (k_max < 1) return 0;
    if (mf_seed(sc, x0, ng0, n_lift, y, time, k_max, r0, h0, ch) < 1) return 0;
    Frame fy = frame_from_normal(ny);
    if (!mf_newton_beta(sc, ch, x0, ng0, y, fy.s, fy.t, time, MF_NEE_BETA_MIN, J)) return 0;
    for (int i = 0; i < ch->k; ++i) {
        float3 a = i > 0 ? ch->v[i - 1].p : x0, b = i + 1 < ch->k ? ch->v[i + 1].p : y;
        if (mlt_dot(a - ch->v[i].p, ch->v[i].ns) * mlt_dot(b - ch->v[i].p, ch->v[i].ns) >= 0.0f) return 0;
    }
    for (int i = 0; i < ch->k; ++i)    /* the edges into sphere vertices (mf_trace_to) */
        if (ch->v[i].prim >= sc->n_tris
            && !mf_clear(sc, i > 0 ? ch->v[i - 1].p : x0, i > 0 ? ch->v[i - 1].ng : ng0, ch->v[i].p, 1.0f, time))
            return 0;
    const MfVertex* last = &ch->v[ch->k - 1];
    return mf_clear(sc, last->p, last->ng, y, 0.999f, time);
}

/* mf_connect_lift with the straight seed always. */
MLT_INLINE int mf_connect(const SceneData* sc, float3 x0, float3 ng0, float3 y, float3 ny, float time, int k_max,
                          const Ray* r0, const Hit* h0, MfChain* ch, float* J)
{
    return mf_connect_lift(sc, x0, ng0, (float3)(0.0f), y, ny, time, k_max, r0, h0, ch, J);
}

/* The chain's radiance throughput toward x0 (each refraction's f, discrete lobes: weight x
 * probability) and the probability that BSDF sampling from x0's side picks its lobes. */
MLT_INLINE float3 mf_throughput(const SceneData* sc, const MfChain* ch, float3 x0, float3 y, float* sel)
{
    float3 t = (float3)(1.0f);
    *sel = 1.0f;
    for (int i = 0; i < ch->k; ++i) {
        const MfVertex* v = &ch->v[i];
        float3 a = i > 0 ? ch->v[i - 1].p : x0, b = i + 1 < ch->k ? ch->v[i + 1].p : y;
        Frame f = frame_from_normal(v->ns);
        float3 wi = frame_to_local(&f, mlt_normalize(a - v->p)), wo = frame_to_local(&f, mlt_normalize(b - v->p));
        BsdfSample bs = bsdf_delta_lobe(sc, &sc->materials[v->material], v->uv, wi, wo);
        t *= bs.weight * bs.pdf_w;
        *sel *= bs.pdf_w;
    }
    return t;
}

/* Area density of light sampling from x choosing point y (geometric normal n_y) of light li:
 * area_pdf_w's solid-angle density over cos / d^2; for a sphere seen from outside, zero
 * beyond the cap it samples. */
MLT_INLINE float mf_light_pdf_area(const SceneData* sc, uint li, float3 x, float3 y, float3 n_y, float time)
{
    __global const Light* l = &sc->lights[li];
    if (l->type != MLT_LIGHT_TRIANGLE && l->type != MLT_LIGHT_SPHERE) return 0.0f;
    float3 d = x - y;
    float d2 = mlt_dot(d, d);
    if (l->type == MLT_LIGHT_SPHERE) {
        __global const Sphere* s = &sc->spheres[l->prim - sc->n_tris];
        float3 dc = sphere_center(s, time) - x;
        if (sphere_light_outside(s, mlt_dot(dc, dc)) && mlt_dot(y - sphere_center(s, time), d) <= 0.0f) return 0.0f;
    }
    return area_pdf_w(sc, li, x, y, n_y, time) * mlt_fabs(mlt_dot(n_y, d)) * mlt_rsqrt(d2) / d2;
}

/* ---------------------------------------------------------------- manifold next-event estimation
 * (integrators/path.h, -D MLT_PATH_MANIFOLD_NEE). From a non-delta vertex x0 whose light
 * sample y is hidden behind smooth dielectrics only, the refraction chain to y is solved
 * (mf_connect, the seed being the segment x0 -> y); the estimate is f(x0) T(chain) Le(y) J /
 * p_L(y), p_L the light-sampling density of y per area. Emitter hits of BSDF sampling reach
 * the same paths (x0, then refractions only, then the light): both are weighted by the
 * balance heuristic between p_L and p_B = p_bsdf(x0) P(lobes) J, the density of BSDF
 * sampling per area of y. The solve from (x0, y) is deterministic, so a BSDF-sampled path
 * counts as the manifold strategy's only where solving from its own x0 and y gives it back
 * (mnee_bsdf_weight); elsewhere its weight is 1. The weights of every path sum to 1. */

/* What a path tracer keeps about the walk since its last non-delta vertex. */
typedef struct {
    float3 x0, ng0;       /* the last non-delta vertex */
    float3 nl0;           /* its seed-lifting side (mnee_lift_normal) */
    float pdf_w;          /* BSDF density of the direction sampled there */
    float sel;            /* product of the delta lobes' probabilities since */
    int k;                /* refractions since (-1: none yet, or not a chain of refractions) */
    uint depth0;          /* x0's depth */
    float3 v[MLT_MANIFOLD_MAX];
} MneeTrack;

MLT_INLINE void mnee_track_init(MneeTrack* t)
{
    t->k = -1; t->x0 = (float3)(0.0f); t->ng0 = t->x0; t->nl0 = t->x0; t->pdf_w = 0.0f; t->sel = 0.0f; t->depth0 = 0u;
}

/* The seed-lifting side of a vertex of material m with geometric normal ng, w (world, any
 * length) toward the vertex before it: ng turned toward w on a diffuse surface, else none
 * (0). */
MLT_INLINE float3 mnee_lift_side(__global const Material* m, float3 ng, float3 w)
{
    if (m->type != MLT_BSDF_DIFFUSE) return (float3)(0.0f);
    return mlt_dot(ng, w) > 0.0f ? ng : -ng;
}

/* The side whose tangent plane lifts the seeds from s (mf_seed): the geometric normal toward
 * wi (local) on a diffuse surface, which reflects only; 0 elsewhere (straight seeds). */
MLT_INLINE float3 mnee_lift_normal(__global const Material* m, const Surface* s, float3 wi)
{
    return mnee_lift_side(m, s->ng, frame_to_world(&s->frame, wi));
}

/* After BSDF sampling bs at s (wi local, depth): start a chain or extend it. */
MLT_INLINE void mnee_track(MneeTrack* t, __global const Material* m, const Surface* s, float3 wi,
                           const BsdfSample* bs, uint depth)
{
    if (!bs->delta) {
        t->x0 = s->p; t->ng0 = s->ng; t->nl0 = mnee_lift_normal(m, s, wi); t->pdf_w = bs->pdf_w; t->sel = 1.0f; t->k = 0; t->depth0 = depth;
    } else if (t->k >= 0) {
        int refract = (wi.z > 0.0f) != (bs->wo.z > 0.0f);
        if (m->type == MLT_BSDF_DIELECTRIC && refract && t->k < (int)MLT_MANIFOLD_MAX) {
            t->v[t->k++] = s->p;
            t->sel *= bs->pdf_w;
        } else t->k = -1;
    }
}

/* Whether a chain to the light sample can exist, from the shadow ray traced to it (if
 * traced): the segment is blocked, and by a dielectric (a segment that meets anything else
 * has no seed: mf_seed would fail, so skipping it changes nothing). */
MLT_INLINE int mnee_may_connect(const SceneData* sc, int traced, uint prim)
{
    if (!traced) return 1;
    if (prim == NULL_INDEX) return 0;
    uint mat = prim < sc->n_tris ? sc->tri_info[prim].material : sc->spheres[prim - sc->n_tris].material;
    return sc->materials[mat].type == MLT_BSDF_DIELECTRIC;
}

/* Interfaces a chain from a vertex at depth may have within max_depth segments (0: none). */
MLT_INLINE int mnee_k_max(uint depth, uint max_depth)
{
    if (depth + 3u > max_depth || depth + 3u < depth) return 0;
    return (int)min(max_depth - depth - 2u, (uint)MLT_MANIFOLD_MAX);
}

/* Whether x0 lies on the emitting side (normal n_e) of light point y: the manifold strategy
 * solves only such (x0, y), for light sampling's paths and BSDF sampling's alike (where x0
 * is behind a one-sided light, as the ceiling is behind cbox's, the seed segment is clear
 * or its chain would have to turn round the light's plane). */
MLT_INLINE int mnee_front(float3 x0, float3 y, float3 n_e) { return mlt_dot(n_e, x0 - y) > 0.0f; }

/* The manifold strategy's weighted estimate from s (material m, wi local) with the light
 * sample ls (beta not applied); traced: the shadow ray r0 was traced to ls, meeting h0. */
MLT_INLINE float3 mnee_estimate(const SceneData* sc, const Surface* s, __global const Material* m, float3 wi,
                                const LightSample* ls, int k_max, int traced, const Ray* r0, const Hit* h0,
                                float time)
{
    if (ls->light == NULL_INDEX || ls->delta || !(ls->dist < MLT_INF) || k_max < 1) return (float3)(0.0f);
    if (!mnee_front(s->p, ls->p, ls->n)) return (float3)(0.0f);
    float3 nl = mnee_lift_normal(m, s, wi);
    int lifted = mf_seed_lifted(s->p, nl, ls->p);    /* the shadow ray is not the seed's first ray */
    if (!lifted && !mnee_may_connect(sc, traced, h0->prim)) return (float3)(0.0f);
    MfChain ch;
    float J;
    if (!mf_connect_lift(sc, s->p, s->ng, nl, ls->p, ls->n, time, k_max, traced && !lifted ? r0 : 0,
                         traced && !lifted ? h0 : 0, &ch, &J))
        return (float3)(0.0f);
    float pdf_b;
    float3 w01 = mlt_normalize(ch.v[0].p - s->p);
    float3 f = bsdf_eval(sc, m, s->uv, wi, frame_to_local(&s->frame, w01), &pdf_b);
    float3 Le = area_emitted(sc, ls->light, ls->n, mlt_normalize(ch.v[ch.k - 1].p - ls->p));
    float p_l = mf_light_pdf_area(sc, ls->light, s->p, ls->p, ls->n, time);
    if (!(max3(f) > 0.0f) || !(max3(Le) > 0.0f) || !(p_l > 0.0f)) return (float3)(0.0f);
    float sel;
    float3 T = mf_throughput(sc, &ch, s->p, ls->p, &sel);
    return f * T * Le * (J / (p_l + pdf_b * sel * J));
}

/* The balance weight of a BSDF-sampled emitter hit e (light e->light) after the walk t;
 * after a chain of refractions the solve from (x0, e) does not give back (the manifold
 * strategy cannot make the path), `unsolved` (path.h: path_hook_mnee_unsolved, 1 but in mlt's
 * side pass with -D MLT_SPLIT_DIRECT_SOLVED). */
MLT_INLINE float mnee_bsdf_weight(const SceneData* sc, const MneeTrack* t, const Surface* e, uint max_depth, float time,
                                  float unsolved)
{
    if (t->k < 1) return 1.0f;
    if (!mnee_front(t->x0, e->p, emitting_normal(e->ng, e->ns))) return unsolved;
    MfChain ch;
    float J;
    if (!mf_connect_lift(sc, t->x0, t->ng0, t->nl0, e->p, e->ng, time, mnee_k_max(t->depth0, max_depth), 0, 0, &ch, &J)
        || !mf_chain_is(&ch, t->x0, t->v, t->k))
        return unsolved;
    float p_l = mf_light_pdf_area(sc, e->light, t->x0, e->p, e->ng, time);
    float p_b = t->pdf_w * t->sel * J;
    return p_b / (p_b + p_l);
}

#endif
