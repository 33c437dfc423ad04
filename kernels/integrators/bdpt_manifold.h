/* Manifold next-event estimation as an extra strategy of BDPT (-D MLT_BDPT_MANIFOLD_NEE;
 * integrators/bdpt_sample.h calls it, integrators/manifold.h solves the chains).
 *
 * The strategy: from camera vertex D = cam[t - 1] (t >= 2, connectible), with the light
 * sample y that strategy s = 1 draws there (the same primary-sample coordinates), the
 * refraction chain S_1 .. S_k from D to y through smooth dielectrics is solved (mf_connect;
 * 1 <= k <= min(max_depth - t, MLT_MANIFOLD_MAX)), and the path cam[0 .. t) S_1 .. S_k y
 * contributes beta(D) f(D) T(chain) Le(y) J / p_L(y), J = d(omega at D) / dA(y) the
 * generalised geometry term, p_L the light sampler's density of y per area.
 *
 * MIS. Of BDPT's strategies, a path (prefix) D S+ L is made by s = 0 (the camera subpath
 * refracts through the chain into the emitter) and by every connection whose light subpath
 * holds y, the whole chain and D (s >= k + 2, light tracing t = 1 included, where the
 * connection's two vertices are not delta); s = 1 .. k + 1 connect next to a delta vertex
 * and cannot. Where the manifold strategy makes the path too (the solve from its D and y
 * returns its chain, k within the strategy's k_max), the power heuristic over all of them:
 * with w_0 s = 0's BDPT weight of the path and rho = p_M / p_0 = p_L / p_B (p_B = p_bsdf(D ->
 * S_1) P(refraction lobes) J, s = 0's density of y per area, the camera prefix in common),
 * R = rho^2 w_0 is the manifold strategy's p^2 over the sum of BDPT's, so every BDPT
 * strategy's weight is divided by 1 + R and the manifold strategy takes R / (1 + R). A
 * connection (s, t) finds w_0 = w_s prod_{j < s} (pdf_rev_j / pdf_fwd_j)^2 over its light
 * vertices (the connection's reverse densities at light[s - 1], light[s - 2]). The solve
 * from (D, y) is deterministic, so every path's weights sum to 1.
 *
 * w_0 of a manifold path is bdpt_mis_weight's s = 0 weight of that path: the chain and y are
 * written after cam[t - 1] as the camera subpath would have them (delta vertices with
 * their lobes' probabilities as densities, as bdpt_walk records them), weighed, and the
 * vertices there restored. */
#ifndef MLT_BDPT_MANIFOLD_H
#define MLT_BDPT_MANIFOLD_H

#ifdef MLT_BDPT_LENGTH_HOOK
#error "manifold next-event estimation is not a part of a length-hooked BDPT (mmlt, mlt)"
#endif

/* Interfaces a chain from camera vertex cam[t - 1] may have (0: none). */
MLT_INLINE int bdmf_k_max(uint t, uint max_depth)
{
    uint lim = min(max_depth, (uint)BDPT_CAM_CAP - 1u);
    return t + 1u > lim ? 0 : (int)min(lim - t, (uint)MLT_MANIFOLD_MAX);
}

/* f (times the cosine) of camera vertex d toward w (radiance transport) and the solid-angle
 * density of sampling w there. */
MLT_INLINE float3 bdmf_eval(const SceneData* sc, const PathVertex* d, float3 w, float* pdf_w)
{
    Frame fr = frame_from_normal(d->ns);
    *pdf_w = 0.0f;
    return bsdf_eval(sc, &sc->materials[d->material], d->uv, frame_to_local(&fr, d->wi), frame_to_local(&fr, w), pdf_w);
}

/* Is surface vertex v (neighbours at a, b) a refraction sampled on a smooth dielectric, the
 * kind of vertex mf_seed builds chains of (integrators/path_split_vertex.h)? */
MLT_INLINE int bdmf_refraction(const SceneData* sc, const PathVertex* v, float3 a, float3 b)
{
    return v->type == VTX_SURFACE && path_split_refraction(&sc->materials[v->material], v->delta,
                                                           mlt_dot(a - v->p, v->ns), mlt_dot(b - v->p, v->ns));
}

/* R = rho^2 w_0 from the two densities of y per area and s = 0's weight w_0. */
MLT_INLINE float bdmf_r(float p_l, float p_b, float w0)
{
    float rho = p_l / p_b;
    return p_b > 0.0f && mlt_isfinite(rho) ? rho * rho * w0 : 0.0f;
}

/* s = 0's BDPT weight of the path cam[0 .. t) ch y (light li, normal n_y), D = cam[t - 1]
 * sampling S_1 with solid-angle density pdf_d. cam[t .. t + k] are overwritten and
 * restored. */
MLT_INLINE float bdmf_hit_mis(const SceneData* sc, float4 world, float time, PathVertex* cam, uint t,
                              PathVertex* light, const MfChain* ch, float pdf_d, float3 y, float3 n_y, uint li)
{
    uint k = (uint)ch->k;
    PathVertex saved[MLT_MANIFOLD_MAX + 1u];
    for (uint i = 0u; i <= k; ++i) saved[i] = cam[t + i];
    PathVertex* d = &cam[t - 1u];
    float d_rev = d->pdf_rev, dm_rev = cam[t - 2u].pdf_rev;
    int d_delta = d->delta;
    for (uint i = 0u; i <= k; ++i) {
        PathVertex* v = &cam[t + i];
        if (i < k) {
            const MfVertex* mv = &ch->v[i];
            v->p = mv->p; v->ng = mv->ng; v->ns = mv->ns; v->uv = mv->uv;
            v->material = mv->material; v->light = NULL_INDEX; v->delta = 1;
        } else {
            v->p = y; v->ng = v->ns = n_y; v->uv = (float2)(0.0f);
            v->material = 0u; v->light = li; v->delta = 0;
        }
        v->type = VTX_SURFACE; v->infinite = 0; v->on_surface = 1;
        v->beta = (float3)(0.0f); v->pdf_rev = 0.0f;
        v->wi = mlt_normalize(cam[t + i - 1u].p - v->p);
    }
    d->delta = 0;
    cam[t].pdf_fwd = pdf_w_to_area(pdf_d, d, &cam[t]);
    for (uint i = 0u; i < k; ++i) {      /* chain vertex t + i: its lobe both ways */
        PathVertex* v = &cam[t + i];
        Frame fr = frame_from_normal(v->ns);
        float3 wi = frame_to_local(&fr, v->wi), wo = frame_to_local(&fr, mlt_normalize(cam[t + i + 1u].p - v->p));
        __global const Material* m = &sc->materials[v->material];
        cam[t + i + 1u].pdf_fwd = pdf_w_to_area(bsdf_delta_pdf(sc, m, v->uv, wi, wo), v, &cam[t + i + 1u]);
        cam[t + i - 1u].pdf_rev = pdf_w_to_area(bsdf_delta_pdf(sc, m, v->uv, wo, wi), v, &cam[t + i - 1u]);
    }
    cam[t - 2u].pdf_rev = vertex_pdf(sc, world, d, &cam[t], &cam[t - 2u]);
    float w = bdpt_mis_weight(sc, world, time, cam, t + k + 1u, light, 0u, mis_none(), 0);
    for (uint i = 0u; i <= k; ++i) cam[t + i] = saved[i];
    d->pdf_rev = d_rev; d->delta = d_delta; cam[t - 2u].pdf_rev = dm_rev;
    return w;
}

/* The manifold strategy's path from cam[t - 1] to the point y (normal n_y) on area light li:
 * its unweighted contribution, its weight in *w, its chain in *ch (ch->k = 0 where there is
 * none) and its segments in *segments. */
MLT_INLINE float3 bdmf_connect_to(const SceneData* sc, float4 world, float time, PathVertex* cam, uint t,
                                  PathVertex* light, uint max_depth, float3 y, float3 n_y, uint li, MfChain* ch,
                                  float* w, uint* segments)
{
    *w = 0.0f; *segments = 0u; ch->k = 0;
    float3 zero = (float3)(0.0f);
    int k_max = bdmf_k_max(t, max_depth);
    PathVertex* pt = &cam[t - 1u];
    if (t < 2u || k_max < 1 || !vertex_connectible(sc, pt)) return zero;
    if (!mnee_front(pt->p, y, n_y)) return zero;          /* as path's: D on the emitting side */
    float J;
    if (!mf_connect(sc, pt->p, pt->ng, y, n_y, time, k_max, 0, 0, ch, &J)) { ch->k = 0; return zero; }
    float pdf_d;
    float3 f = bdmf_eval(sc, pt, mlt_normalize(ch->v[0].p - pt->p), &pdf_d);
    float3 Le = area_emitted(sc, li, n_y, mlt_normalize(ch->v[ch->k - 1].p - y));
    float p_l = mf_light_pdf_area(sc, li, pt->p, y, n_y, time);
    if (!(max3(f) > 0.0f) || !(max3(Le) > 0.0f) || !(p_l > 0.0f)) return zero;
    float sel;
    float3 T = mf_throughput(sc, ch, pt->p, y, &sel);
    float w0 = bdmf_hit_mis(sc, world, time, cam, t, light, ch, pdf_d, y, n_y, li);
    float R = bdmf_r(p_l, pdf_d * sel * J, w0);     /* 0 where s = 0 cannot make the path */
    *w = R / (1.0f + R);
    *segments = t + (uint)ch->k;
    return pt->beta * f * T * Le * (J / p_l);
}

/* The manifold strategy from cam[t - 1] with the light sample s = 1 draws there (unweighted
 * contribution; its weight in *w, its path's segments in *segments). */
MLT_INLINE float3 bdmf_connect(const SceneData* sc, const Pss* ps, const BdLayout* lay, float4 world, float time,
                               PathVertex* cam, uint t, PathVertex* light, uint max_depth, float* w, uint* segments)
{
    *w = 0.0f; *segments = 0u;
    if (t < 2u || bdmf_k_max(t, max_depth) < 1 || !vertex_connectible(sc, &cam[t - 1u])) return (float3)(0.0f);
    float u[BD_NEE_DIMS];
    pss_get_n(ps, lay->conn_nee + BD_NEE_DIMS * (t - 1u), BD_NEE_DIMS, u);
    LightSample ls = light_sample(sc, cam[t - 1u].p, time, u[0], (float2)(u[1], u[2]));
    if (ls.light == NULL_INDEX || ls.delta || !(ls.dist < MLT_INF) || !(ls.pdf_w > 0.0f)) return (float3)(0.0f);
    MfChain ch;
    return bdmf_connect_to(sc, world, time, cam, t, light, max_depth, ls.p, ls.n, ls.light, &ch, w, segments);
}

/* Does the solve from (D = d, y) return the path's own chain of k refractions? The path's
 * chain vertex i is v0[i * step] (step +1 along a camera subpath, -1 along a light subpath),
 * the one before it v0[(i - 1) * step], D for i = 0; a solver vertex within MF_SAME_TOL of
 * that edge's length counts as the same. Also gives p_L of y from D, P(lobes) (*sel), J and
 * the chain's first vertex S_1. */
MLT_INLINE int bdmf_same_chain(const SceneData* sc, const PathVertex* d, const PathVertex* v0, int step, int k,
                               int k_max, const PathVertex* y, float time, float* p_l, float* sel, float* J, float3* s1)
{
    MfChain ch;
    float3 p[MLT_MANIFOLD_MAX];
    for (int i = 0; i < k && i < (int)MLT_MANIFOLD_MAX; ++i) p[i] = v0[i * step].p;
    if (!mf_connect(sc, d->p, d->ng, y->p, y->ng, time, k_max, 0, 0, &ch, J) || !mf_chain_is(&ch, d->p, p, k)) return 0;
    mf_throughput(sc, &ch, d->p, y->p, sel);
    *p_l = mf_light_pdf_area(sc, y->light, d->p, y->p, y->ng, time);
    *s1 = ch.v[0].p;
    return 1;
}

/* rho = p_L / p_B of the camera subpath cam[0 .. t) ending on an emitter, where the manifold
 * strategy makes it too (else 0). */
MLT_INLINE float bdmf_hit_rho(const SceneData* sc, const PathVertex* cam, uint t, uint max_depth, float time)
{
    const PathVertex* y = &cam[t - 1u];
    if (t < 4u || y->infinite || !y->on_surface || y->light == NULL_INDEX) return 0.0f;
    uint j = t - 2u;
    while (j > 1u && t - 2u - j < MLT_MANIFOLD_MAX && bdmf_refraction(sc, &cam[j], cam[j - 1u].p, cam[j + 1u].p)) --j;
    int k = (int)(t - 2u - j);
    const PathVertex* d = &cam[j];
    if (k < 1 || d->delta || !vertex_connectible(sc, d) || k > bdmf_k_max(j + 1u, max_depth)) return 0.0f;
    if (!mnee_front(d->p, y->p, emitting_normal(y->ng, y->ns))) return 0.0f;
    float p_l, sel, J, pdf_d;
    float3 s1;
    if (!bdmf_same_chain(sc, d, &cam[j + 1u], 1, k, bdmf_k_max(j + 1u, max_depth), y, time, &p_l, &sel, &J, &s1))
        return 0.0f;
    bdmf_eval(sc, d, mlt_normalize(s1 - d->p), &pdf_d);
    float rho = p_l / (pdf_d * sel * J);
    return mlt_isfinite(rho) ? rho : 0.0f;
}

/* What a light subpath starts with, for the weights of its connections: y = light[0] on an
 * area light, k refractions light[1 .. k], D = light[k + 1] connectible, and the solve from
 * (D, y) returns that chain (k = 0: not so); p_L of y from D, P(lobes) J, S_1. */
typedef struct {
    int k;
    float p_l, sel_j;
    float3 s1;
} BdmfLight;

MLT_INLINE void bdmf_light_init(const SceneData* sc, const PathVertex* light, uint nl, float time, BdmfLight* b)
{
    b->k = 0; b->p_l = 0.0f; b->sel_j = 0.0f; b->s1 = (float3)(0.0f);
    const PathVertex* y = &light[0];
    if (nl < 3u || y->infinite || !y->on_surface || y->light == NULL_INDEX) return;
    uint j = 1u;
    while (j + 1u < nl && j <= MLT_MANIFOLD_MAX && bdmf_refraction(sc, &light[j], light[j - 1u].p, light[j + 1u].p)) ++j;
    int k = (int)j - 1;
    const PathVertex* d = &light[j];
    if (k < 1 || d->type != VTX_SURFACE || !vertex_connectible(sc, d) || !mnee_front(d->p, y->p, y->ng)) return;
    float p_l, sel, J;
    float3 s1;
    if (!bdmf_same_chain(sc, d, &light[(uint)k], -1, k, MLT_MANIFOLD_MAX, y, time, &p_l, &sel, &J, &s1)) return;
    b->p_l = p_l;
    b->sel_j = sel * J;
    b->s1 = s1;
    b->k = b->p_l > 0.0f ? k : 0;
}

/* BDPT's weight w of strategy (s, t), divided by 1 + R where the manifold strategy makes its
 * path too (s = 0 after a refraction chain; s >= k + 2 on a light subpath that starts as bl
 * says). */
MLT_INLINE float bdmf_reweigh(const SceneData* sc, const Pss* ps, const BdLayout* lay, float4 world, float time,
                              PathVertex* cam, uint t, const PathVertex* light, uint s, const BdmfLight* bl,
                              uint max_depth, float w)
{
    if (s == 0u) {
        float rho = bdmf_hit_rho(sc, cam, t, max_depth, time);
        return w / (1.0f + rho * rho * w);
    }
    uint k = (uint)bl->k;
    if (bl->k < 1 || s < k + 2u || (uint)bdmf_k_max(t + s - k - 1u, max_depth) < k) return w;
    const PathVertex* d = &light[k + 1u];
    if (s > k + 2u && d->delta) return w;
    PathVertex pt = cam[t - 1u];          /* the connection's camera vertex (t = 1: the lens point) */
    if (t == 1u) {
        float u[BD_LENS_DIMS];
        pss_get_n(ps, lay->conn_lens + BD_LENS_DIMS * (s - 1u), BD_LENS_DIMS, u);
        CameraSample cs;
        if (!camera_sample_wi(sc->cam, light[s - 1u].p, (float2)(u[0], u[1]), &cs)) return w;
        pt.p = cs.p_lens;
    }
    const PathVertex* qs = &light[s - 1u];
    const PathVertex* qsm = &light[s - 2u];
    PathVertex dv = *d;                   /* D with its camera-side neighbour */
    dv.wi = mlt_normalize((s > k + 2u ? light[k + 2u].p : pt.p) - d->p);
    float pdf_d;
    bdmf_eval(sc, &dv, mlt_normalize(bl->s1 - d->p), &pdf_d);
    float prod = sqr(remap0(vertex_pdf(sc, world, qs, &pt, qsm)) / remap0(qsm->pdf_fwd))
               * sqr(remap0(vertex_pdf(sc, world, &pt, t > 1u ? &cam[t - 2u] : &pt, qs)) / remap0(qs->pdf_fwd));
    for (uint j = 0u; j + 2u < s; ++j) prod *= mis_ratio(&light[j]);
    return w / (1.0f + bdmf_r(bl->p_l, pdf_d * bl->sel_j, w * prod));
}

#endif
