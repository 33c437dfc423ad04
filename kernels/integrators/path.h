/* Unidirectional path tracer: next-event estimation and BSDF sampling combined by MIS
 * (power-free balance heuristic, as Mitsuba 3's `path`), Russian roulette from rr_depth.
 * max_depth counts path segments exactly as Mitsuba 3 does (1: emitters seen directly).
 * Every random number comes from the PSS (pss_get_n), so PSSMLT runs this same function.
 * -D MLT_PATH_MANIFOLD_NEE: also manifold next-event estimation through smooth dielectrics
 * (integrators/manifold.h), MIS-weighted against the BSDF-sampled emitter hits it covers.
 *
 * The per-vertex weight hook. A program that renders only a share of path space (mlt's side
 * pass, integrators/mlt_side.cl) defines MLT_PATH_HOOK before including this file, and with
 * it:
 *   PathHook                   the hook's state along one walk;
 *   MLT_PATH_HOOK_PARAMS/ARGS  its extra parameters of path_li .. path_trace_records, as a
 *                              parameter list and as arguments (each with a leading comma);
 *   path_hook_init(&hk MLT_PATH_HOOK_ARGS)  the state at the camera;
 *   path_hook_emitter(&hk)     the weight of a contribution that ends on an emitter at the
 *                              next vertex (or on the environment after it);
 *   path_hook_nee(&hk)         the weight of next-event estimation from the next vertex;
 *   path_hook_mnee(&hk, p, prev_p)  with -D MLT_PATH_MANIFOLD_NEE, the weight of manifold
 *                              next-event estimation from the vertex p (prev_p: the one
 *                              before), which must be the hook's weight at the emitter hits
 *                              of the same paths (their MIS weights sum to 1 with it): 0
 *                              skips the solve;
 *   path_hook_mnee_unsolved(&hk)  with -D MLT_PATH_MANIFOLD_NEE, the weight of an emitter
 *                              hit at the next vertex after a chain of refractions that the
 *                              manifold strategy's solve does not give back;
 *   path_hook_scatter(&hk, p, prev_p, &bs, m, wi)  after the BSDF sample bs at p (prev_p:
 *                              the vertex before, m its material, wi the local direction
 *                              toward the previous vertex): 0 ends the walk, every later
 *                              contribution weighing 0.
 * Without it (below), every weight is 1 and no walk ends by it. */
#ifndef MLT_PATH_H
#define MLT_PATH_H

#ifdef MLT_PATH_MANIFOLD_NEE
#define PATH_SHADOW_ANY_HIT 0    /* the seed of the manifold chain starts from the closest hit */
#else
#define PATH_SHADOW_ANY_HIT 1
#endif

MLT_INLINE float mis_balance(float a, float b) { return a > 0.0f ? a / (a + b) : 0.0f; }

#ifndef MLT_PATH_HOOK
typedef struct { int none; } PathHook;
#define MLT_PATH_HOOK_PARAMS
#define MLT_PATH_HOOK_ARGS
MLT_INLINE void path_hook_init(PathHook* hk) { hk->none = 0; }
MLT_INLINE float path_hook_emitter(const PathHook* hk) { (void)hk; return 1.0f; }
MLT_INLINE float path_hook_nee(const PathHook* hk) { (void)hk; return 1.0f; }
MLT_INLINE float path_hook_mnee(const PathHook* hk, float3 p, float3 prev_p)
{
    (void)hk; (void)p; (void)prev_p;
    return 1.0f;
}
MLT_INLINE float path_hook_mnee_unsolved(const PathHook* hk) { (void)hk; return 1.0f; }
MLT_INLINE int path_hook_scatter(PathHook* hk, float3 p, float3 prev_p, const BsdfSample* bs,
                                 __global const Material* m, float3 wi)
{
    (void)hk; (void)p; (void)prev_p; (void)bs; (void)m; (void)wi;
    return 1;
}
#endif

MLT_INLINE float3 path_li(const SceneData* sc, const Pss* ps, Ray ray, uint max_depth, uint rr_depth
                          MLT_PATH_HOOK_PARAMS)
{
    float3 L = (float3)(0.0f), beta = (float3)(1.0f);
    float eta = 1.0f, prev_pdf_w = 1.0f;
    int prev_delta = 1;
    float3 prev_p = ray.o;
    uint hide = sc->cam->hide_emitters;
    PathHook hk;
    path_hook_init(&hk MLT_PATH_HOOK_ARGS);
#ifdef MLT_PATH_MANIFOLD_NEE
    MneeTrack mt;
    mnee_track_init(&mt);
#endif
    for (uint depth = 0u;; ) {
        Hit h = bvh_intersect(sc, &ray, 0);
        if (h.prim == NULL_INDEX) {
            if (sc->env_light != NULL_INDEX && !(depth == 0u && hide)) {
                float pdf_l;
                float3 Le = infinite_eval(sc, sc->env_light, ray.d, &pdf_l) * path_hook_emitter(&hk);
                L += beta * Le * (prev_delta ? 1.0f : mis_balance(prev_pdf_w, pdf_l));
            }
            break;
        }
        Surface s = surface_at(sc, &ray, &h);
        float3 wi_w = -ray.d;
        if (s.light != NULL_INDEX && !(depth == 0u && hide)) {
            float3 Le = area_emitted(sc, s.light, s.ns, wi_w) * path_hook_emitter(&hk);
            if (max3(Le) > 0.0f) {
                float w = 1.0f;
                if (!prev_delta) w = mis_balance(prev_pdf_w, area_pdf_w(sc, s.light, prev_p, s.p, s.ng, ray.time));
#ifdef MLT_PATH_MANIFOLD_NEE
                else w = mnee_bsdf_weight(sc, &mt, &s, max_depth, ray.time, path_hook_mnee_unsolved(&hk));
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
            ls.Li *= path_hook_nee(&hk);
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
            float w_mnee = path_hook_mnee(&hk, s.p, prev_p);
            if (w_mnee > 0.0f)
                L += beta * (mnee_estimate(sc, &s, m, wi, &ls, mnee_k_max(depth, max_depth), nee_traced, &nee_ray,
                                           &nee_hit, ray.time) * w_mnee);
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
        if (!path_hook_scatter(&hk, s.p, prev_p, &bs, m, wi)) break;   /* the rest weighs 0 */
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
                              uint max_depth, uint rr_depth MLT_PATH_HOOK_PARAMS, float2* film_out)
{
    float u[PSS_VERTEX_BASE];
    pss_get_n(ps, 0u, PSS_VERTEX_BASE, u);
    float2 film = film_origin + (float2)(u[PSS_FILM_X], u[PSS_FILM_Y]) * film_scale;
    *film_out = film;
    Ray r = camera_ray(sc->cam, film, (float2)(u[PSS_LENS_U], u[PSS_LENS_V]), u[PSS_TIME]);
    return path_li(sc, ps, r, max_depth, rr_depth MLT_PATH_HOOK_ARGS);
}

#endif
