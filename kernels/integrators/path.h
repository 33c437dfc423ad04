/* Unidirectional path tracer: next-event estimation and BSDF sampling combined by MIS
 * (power-free balance heuristic, as Mitsuba 3's `path`), Russian roulette from rr_depth.
 * max_depth counts path segments exactly as Mitsuba 3 does (1: emitters seen directly).
 * Every random number comes from the PSS (pss_get_n), so PSSMLT runs this same function.
 * -D MLT_PATH_MLT_SIDE: the part of path space mlt renders apart from its chains: each
 * contribution times 1 for a path on which the camera sees an emitter directly or through
 * delta bounces alone (E S* L, bdpt.h path_specular_only), else 1 - h (bdpt.h
 * path_short_edge_h with d0 = short_edge; h = 1 when short_edge is 0). A walk ends as soon
 * as its every later contribution would weigh 0. short_edge is unused otherwise.
 * -D MLT_PATH_MANIFOLD_NEE: also manifold next-event estimation through smooth dielectrics
 * (integrators/manifold.h), MIS-weighted against the BSDF-sampled emitter hits it covers. */
#ifndef MLT_PATH_H
#define MLT_PATH_H

#ifdef MLT_PATH_MANIFOLD_NEE
#define PATH_SHADOW_ANY_HIT 0    /* the seed of the manifold chain starts from the closest hit */
#else
#define PATH_SHADOW_ANY_HIT 1
#endif

MLT_INLINE float mis_balance(float a, float b) { return a > 0.0f ? a / (a + b) : 0.0f; }

MLT_INLINE float3 path_li(const SceneData* sc, const Pss* ps, Ray ray, uint max_depth, uint rr_depth,
                          float short_edge)
{
    float3 L = (float3)(0.0f), beta = (float3)(1.0f);
    float eta = 1.0f, prev_pdf_w = 1.0f;
    int prev_delta = 1;
    float3 prev_p = ray.o;
    uint hide = sc->cam->hide_emitters;
#ifdef MLT_PATH_MLT_SIDE
    int specular = 1;          /* every vertex so far is a delta event */
    int prev_non_delta = 0;    /* the previous vertex is a non-delta surface vertex */
    int pending = 0;           /* the first edge between non-delta vertices ends at the previous
                                  vertex: h_pending, if this vertex turns out delta */
    int h_known = 0;           /* h of every later contribution is h_path */
    float h_pending = 1.0f, h_path = 1.0f;
#else
    (void)short_edge;
#endif
#ifdef MLT_PATH_MANIFOLD_NEE
#ifdef MLT_PATH_MLT_SIDE
#error "manifold next-event estimation is not a part of mlt's side pass"
#endif
    MneeTrack mt;
    mnee_track_init(&mt);
#endif
    for (uint depth = 0u;; ) {
#ifdef MLT_PATH_MLT_SIDE
        /* the side's share of a path that ends at the next vertex: by next-event estimation
         * from it (it is non-delta there, so the path is not E S* L: 1 - h, h = 1 unless
         * known), or on an emitter there (1 as well for E S* L) */
        float side_nee = h_known ? 1.0f - h_path : 0.0f;
        float side_end = specular ? 1.0f : side_nee;
#endif
        Hit h = bvh_intersect(sc, &ray, 0);
        if (h.prim == NULL_INDEX) {
            if (sc->env_light != NULL_INDEX && !(depth == 0u && hide)) {
                float pdf_l;
                float3 Le = infinite_eval(sc, sc->env_light, ray.d, &pdf_l);
#ifdef MLT_PATH_MLT_SIDE
                Le *= side_end;
#endif
                L += beta * Le * (prev_delta ? 1.0f : mis_balance(prev_pdf_w, pdf_l));
            }
            break;
        }
        Surface s = surface_at(sc, &ray, &h);
        float3 wi_w = -ray.d;
        if (s.light != NULL_INDEX && !(depth == 0u && hide)) {
            float3 Le = area_emitted(sc, s.light, s.ns, wi_w);
#ifdef MLT_PATH_MLT_SIDE
            Le *= side_end;
#endif
            if (max3(Le) > 0.0f) {
                float w = 1.0f;
                if (!prev_delta) w = mis_balance(prev_pdf_w, area_pdf_w(sc, s.light, prev_p, s.p, s.ng, ray.time));
#ifdef MLT_PATH_MANIFOLD_NEE
                else w = mnee_bsdf_weight(sc, &mt, &s, max_depth, ray.time);
#endif
                L += beta * Le * w;
            }
        }
        if (depth + 1u >= max_depth) break;

        float u[PSS_VERTEX_DIMS];
        pss_get_n(ps, PSS_VERTEX_BASE + PSS_VERTEX_DIMS * depth, PSS_VERTEX_DIMS, u);
        __global const Material* m = &sc->materials[s.material];
        float3 wi = frame_to_local(&s.frame, wi_w);

        /* next-event estimation */
        if (!bsdf_is_delta(m)) {
            LightSample ls = light_sample(sc, s.p, ray.time, u[PSS_V_LIGHT_SEL],
                                          (float2)(u[PSS_V_LIGHT_U], u[PSS_V_LIGHT_V]));
#ifdef MLT_PATH_MLT_SIDE
            ls.Li *= side_nee;
#endif
            int nee_traced = 0;          /* a shadow ray was traced to the light sample: */
            Ray nee_ray;                 /* it, and what it met (manifold NEE: the closest hit) */
            Hit nee_hit;
            nee_hit.prim = NULL_INDEX;
            if (ls.pdf_w > 0.0f && max3(ls.Li) > 0.0f) {
                float bsdf_pdf;
                float3 f = bsdf_eval(sc, m, s.uv, wi, frame_to_local(&s.frame, ls.dir), &bsdf_pdf);
                if (max3(f) > 0.0f) {
                    Ray sr;
                    sr.o = ray_offset(s.p, s.ng, ls.dir);
                    sr.d = ls.dir; sr.tmin = 0.0f; sr.time = ray.time;
                    sr.tmax = shadow_tmax(s.p, ls.dir, ls.dist);
                    Hit sh = bvh_intersect(sc, &sr, PATH_SHADOW_ANY_HIT);
                    nee_traced = 1; nee_ray = sr; nee_hit = sh;
                    if (sh.prim == NULL_INDEX) {
                        float w = ls.delta ? 1.0f : mis_balance(ls.pdf_w, bsdf_pdf);
                        L += beta * f * ls.Li * (w / ls.pdf_w);
                    }
                }
            }
#ifdef MLT_PATH_MANIFOLD_NEE
            if (mnee_may_connect(sc, nee_traced, nee_hit.prim))
                L += beta * mnee_estimate(sc, &s, m, wi, &ls, mnee_k_max(depth, max_depth),
                                          nee_traced ? &nee_ray : 0, nee_traced ? &nee_hit : 0, ray.time);
#else
            (void)nee_traced; (void)nee_ray; (void)nee_hit;
#endif
        }

        /* BSDF sampling */
        BsdfSample bs = bsdf_sample(sc, m, s.uv, wi, u[PSS_V_LOBE], (float2)(u[PSS_V_BSDF_U], u[PSS_V_BSDF_V]));
        if (bs.pdf_w <= 0.0f || max3(bs.weight) <= 0.0f) break;
#ifdef MLT_PATH_MANIFOLD_NEE
        mnee_track(&mt, m, &s, wi, &bs, depth);
#endif
#ifdef MLT_PATH_MLT_SIDE
        if (!h_known) {
            if (pending) {                       /* a b S ...: split; a b D ...: the chains' */
                h_known = 1;
                h_path = bs.delta ? h_pending : 1.0f;
            } else if (!bs.delta && prev_non_delta) {
                h_pending = short_edge > 0.0f ? short_edge_h(mlt_length(s.p - prev_p), short_edge) : 1.0f;
                pending = h_pending < 1.0f;
                h_known = !pending;
            }
            prev_non_delta = !bs.delta;
        }
        if (!bs.delta) specular = 0;
        if ((!specular && !(short_edge > 0.0f)) || (h_known && h_path >= 1.0f)) break;   /* the rest weighs 0 */
#endif
        float3 wo_w = frame_to_world(&s.frame, bs.wo);
        beta *= bs.weight;
        eta *= bs.eta;
        prev_pdf_w = bs.pdf_w; prev_delta = bs.delta; prev_p = s.p;
        ray.o = ray_offset(s.p, s.ng, wo_w);
        ray.d = wo_w; ray.tmin = 0.0f; ray.tmax = MLT_INF;
        ++depth;

        /* Russian roulette (Mitsuba 3: from depth >= rr_depth, q = min(max(beta) eta^2, 0.95)) */
        float beta_max = max3(beta);
        if (depth >= rr_depth) {
            float q = mlt_fmin(beta_max * eta * eta, 0.95f);
            if (!(u[PSS_V_RR] < q)) break;
            beta /= q;
        }
        if (!(beta_max > 0.0f)) break;
    }
    return L;
}

/* Film position (pixels) + shutter time from the PSS, then the camera ray. For path tracing
 * film_origin is the pixel corner and film_scale = 1; for MLT the origin is 0 and the scale
 * is the film size, so u[0..1] covers the whole image. */
MLT_INLINE float3 path_sample(const SceneData* sc, const Pss* ps, float2 film_origin, float2 film_scale,
                              uint max_depth, uint rr_depth, float short_edge, float2* film_out)
{
    float u[PSS_VERTEX_BASE];
    pss_get_n(ps, 0u, PSS_VERTEX_BASE, u);
    float2 film = film_origin + (float2)(u[PSS_FILM_X], u[PSS_FILM_Y]) * film_scale;
    *film_out = film;
    Ray r = camera_ray(sc->cam, film, (float2)(u[PSS_LENS_U], u[PSS_LENS_V]), u[PSS_TIME]);
    return path_li(sc, ps, r, max_depth, rr_depth, short_edge);
}

#endif
