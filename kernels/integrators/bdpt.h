/* Bidirectional path tracing (Veach 1997, ch. 10; the structure of pbrt-v3's BDPT):
 * a camera subpath and a light subpath per sample, every connection strategy (s light
 * vertices, t camera vertices) of every path length up to max_depth segments, weighted by
 * the power heuristic over all strategies of that path:
 *   s = 0   the camera subpath reaches an emitter (or escapes to the infinite emitter)
 *   s = 1   next-event estimation: an emitter point sampled from camera vertex t - 1
 *   t = 1   light tracing: light vertex s - 1 connected to a lens point, splatted at its
 *           film position (any pixel)
 *   s, t >= 2: a shadow ray between light vertex s - 1 and camera vertex t - 1.
 * (s, t) = (1, 1) is not used: a path of one segment is the camera seeing an emitter,
 * which (0, 2) counts with weight 1.
 *
 * Transport: the camera subpath carries radiance, the light subpath importance: refraction
 * scales only radiance (eta^2), and the light side applies Veach's shading-normal
 * correction |wo.ns| |wi.ng| / (|wo.ng| |wi.ns|) (thesis sec. 5.3), so that both sides
 * estimate the path tracer's measurement. Geometric normals convert densities between solid
 * angle and area; connection cosines use shading normals.
 *
 * MIS: each vertex keeps pdf_fwd (the area density of generating it along its own subpath)
 * and pdf_rev (generating it from the other side); a strategy's weight follows from the
 * ratios of these along the path, squared for the power heuristic. Delta vertices (a
 * specular lobe sampled there) and delta-position lights (point lights) rule out the
 * strategies that would connect at them. A delta vertex's solid-angle densities are its
 * lobe's discrete probabilities (the delta itself is common to every strategy left), turned
 * into area densities with the edges' own cos / d^2, as for any other vertex: across a
 * specular chain the 1 / d^2 of its inner edges then cancel from every ratio, so that, e.g.,
 * light tracing and the camera path compare for E D S L as (1 / area of the light) against
 * the camera's density at D, which is right for any mirror (SmallVCM's recursion does the
 * same). pbrt's convention, a density of 1 after a delta vertex, leaves the ratio of two
 * edges' squared lengths in: on slit (a light 3 m beyond a slit, a glass sphere in its fan)
 * it gave the camera path most of the weight of the caustics and of the light's reflections,
 * the noisiest strategy for them.
 *
 * Capacity: paths of up to MLT_BDPT_MAX_DEPTH segments (a compile-time -D; the host sets
 * it to max_depth, and to MLT_BDPT_UNBOUNDED_CAP for max_depth = -1). The vertices live in
 * private arrays: camera MLT_BDPT_MAX_DEPTH + 1, light MLT_BDPT_MAX_DEPTH. */
#ifndef MLT_BDPT_H
#define MLT_BDPT_H

#ifndef MLT_BDPT_MAX_DEPTH
#define MLT_BDPT_MAX_DEPTH 8
#endif
#define BDPT_CAM_CAP   (MLT_BDPT_MAX_DEPTH + 1)
#define BDPT_LIGHT_CAP (MLT_BDPT_MAX_DEPTH)

/* Primary-sample layout of one BDPT sample: film, lens, time at fixed offsets; then, from
 * `first`, the camera bounces; the light subpath (emitter, point, direction; bounces);
 * connections (NEE per camera vertex, a lens point per light vertex), each block sized for
 * the subpath capacities it is made for (bd_layout). Fixed offsets per layout, so MMLT can
 * perturb each stream on its own; MMLT sizes the blocks for one path length, so that the
 * coordinates a chain can read are a prefix of its vector. */
#define BD_FILM_X        0u
#define BD_LENS_U        2u
#define BD_TIME          4u
#define BD_FIXED_DIMS    5u
#define BD_BOUNCE_DIMS   4u      /* lobe, direction (2), roulette */
#define BD_B_LOBE        0u
#define BD_B_DIR         1u
#define BD_B_RR          3u
#define BD_L_SEL         0u      /* light subpath origin: selection, point (2), direction (2) */
#define BD_L_POS         1u
#define BD_L_DIR         3u
#define BD_LIGHT_DIMS    5u
#define BD_NEE_DIMS      3u      /* per camera vertex t - 1: selection, point (2) */
#define BD_LENS_DIMS     2u      /* per light vertex s - 1 */

typedef struct {
    uint cam_bounce;     /* + BD_BOUNCE_DIMS * bounce */
    uint light_base;     /* the light subpath's origin */
    uint light_bounce;   /* + BD_BOUNCE_DIMS * bounce */
    uint conn_nee;       /* + BD_NEE_DIMS * (t - 1) */
    uint conn_lens;      /* + BD_LENS_DIMS * (s - 1) */
    uint dims;           /* the end of the layout */
} BdLayout;

/* The layout from dimension `first` for camera subpaths of up to cam_cap vertices and light
 * subpaths of up to light_cap. */
MLT_INLINE BdLayout bd_layout(uint first, uint cam_cap, uint light_cap)
{
    BdLayout l;
    l.cam_bounce = first;
    l.light_base = l.cam_bounce + BD_BOUNCE_DIMS * cam_cap;
    l.light_bounce = l.light_base + BD_LIGHT_DIMS;
    l.conn_nee = l.light_bounce + BD_BOUNCE_DIMS * light_cap;
    l.conn_lens = l.conn_nee + BD_NEE_DIMS * cam_cap;
    l.dims = l.conn_lens + BD_LENS_DIMS * light_cap;
    return l;
}

#define VTX_CAMERA  0u
#define VTX_LIGHT   1u      /* the first vertex of a light subpath, or the emitter point of NEE */
#define VTX_SURFACE 2u      /* a surface hit (an emitter's surface included: light != NULL_INDEX) */

typedef struct {
    float3 p;
    float3 ng, ns;      /* geometric / shading normal; camera: axis_z; light: emitting normal;
                           infinite emitter: the unit direction toward it (p unused) */
    float3 wi;          /* unit direction toward the previous vertex of its own subpath */
    float3 beta;        /* subpath throughput up to this vertex */
    float pdf_fwd, pdf_rev;  /* area densities (an infinite emitter's: solid angle) */
    float2 uv;
    uint type, material, light;
    int delta;          /* a delta lobe was sampled here */
    int infinite, on_surface;
} PathVertex;

MLT_INLINE float remap0(float f) { return f != 0.0f ? f : 1.0f; }

/* Is v the vertex of a directional light (a delta in direction: no ray reaches it)? */
MLT_INLINE int light_is_delta_dir(const SceneData* sc, const PathVertex* v)
{
    return v->infinite && v->light != NULL_INDEX && sc->lights[v->light].type == MLT_LIGHT_DIRECTIONAL;
}

MLT_INLINE int vertex_is_light(const PathVertex* v)
{
    return v->type == VTX_LIGHT || v->light != NULL_INDEX;
}

/* Unit direction from vertex a toward vertex b. */
MLT_INLINE float3 vertex_dir(const PathVertex* a, const PathVertex* b)
{
    if (b->infinite) return b->ng;
    if (a->infinite) return -a->ng;
    return mlt_normalize(b->p - a->p);
}

/* Solid-angle density at `from` of the direction toward `to`, as an area density at `to`. */
MLT_INLINE float pdf_w_to_area(float pdf_w, const PathVertex* from, const PathVertex* to)
{
    if (to->infinite) return pdf_w;
    float3 d = to->p - from->p;
    float d2 = mlt_dot(d, d);
    if (!(d2 > 0.0f)) return 0.0f;
    float c = to->on_surface ? mlt_fabs(mlt_dot(to->ng, d)) * mlt_rsqrt(d2) : 1.0f;
    return pdf_w * c / d2;
}

/* Veach's correction of the adjoint BSDF for shading normals (importance transport):
 * w_prev toward the previous vertex (where importance comes from), w_next the other one. */
MLT_INLINE float shading_correction(const PathVertex* v, float3 w_prev, float3 w_next)
{
    float den = mlt_fabs(mlt_dot(w_prev, v->ng)) * mlt_fabs(mlt_dot(w_next, v->ns));
    return den > 0.0f ? mlt_fabs(mlt_dot(w_prev, v->ns)) * mlt_fabs(mlt_dot(w_next, v->ng)) / den : 0.0f;
}

/* BSDF value f (no cosine) at surface vertex v between w_prev and w_next (importance
 * transport: with the shading-normal correction), and the solid-angle densities of sampling
 * w_next from w_prev (pdf_fwd_w) and w_prev from w_next (pdf_rev_w): what MIS asks of a
 * connection vertex. */
MLT_INLINE float3 vertex_f_pdfs(const SceneData* sc, const PathVertex* v, float3 w_prev, float3 w_next, int importance,
                                float* pdf_fwd_w, float* pdf_rev_w)
{
    Frame fr = frame_from_normal(v->ns);
    float3 wo = frame_to_local(&fr, w_next);
    float3 fc = bsdf_eval_bidir(sc, &sc->materials[v->material], v->uv, frame_to_local(&fr, w_prev), wo,
                                importance ? MLT_TRANSPORT_IMPORTANCE : MLT_TRANSPORT_RADIANCE, pdf_fwd_w, pdf_rev_w);
    float3 f = wo.z != 0.0f ? fc / mlt_fabs(wo.z) : (float3)(0.0f);
    return importance ? f * shading_correction(v, w_prev, w_next) : f;
}

/* Area density (at `next`) of emitting toward `next` from emitter vertex v. */
MLT_INLINE float vertex_pdf_light(const SceneData* sc, float4 world, const PathVertex* v, const PathVertex* next)
{
    float3 w = vertex_dir(v, next);
    float3 n_e = v->type == VTX_LIGHT ? v->ng : emitting_normal(v->ng, v->ns);
    float pdf = light_pdf_dir(sc, v->light, n_e, w, world);
    if (!v->infinite) {
        float3 d = next->p - v->p;
        pdf /= mlt_dot(d, d);
    }
    if (next->on_surface) pdf *= mlt_fabs(mlt_dot(next->ng, w));
    return pdf;
}

/* Density of emitter vertex v as the origin of a light subpath (pmf included). */
MLT_INLINE float vertex_pdf_light_origin(const SceneData* sc, const PathVertex* v, float time)
{
    return light_pdf_origin(sc, v->light, v->ng, time);
}

/* Area density (at `next`) of sampling `next` from v, v having been reached from `prev`. */
MLT_INLINE float vertex_pdf(const SceneData* sc, float4 world, const PathVertex* v,
                            const PathVertex* prev, const PathVertex* next)
{
    if (v->type == VTX_LIGHT) return vertex_pdf_light(sc, world, v, next);
    float3 wn = vertex_dir(v, next);
    float pdf_w = 0.0f;
    if (v->type == VTX_CAMERA) {
        pdf_w = camera_pdf_dir_w(sc->cam, v->p, wn);
    } else {
        Frame fr = frame_from_normal(v->ns);
        bsdf_eval(sc, &sc->materials[v->material], v->uv, frame_to_local(&fr, vertex_dir(v, prev)),
                  frame_to_local(&fr, wn), &pdf_w);
    }
    return pdf_w_to_area(pdf_w, v, next);
}

/* Extend a subpath from path[n - 1] along ray (its direction sampled with solid-angle
 * density pdf_dir_w, throughput beta after that sampling) up to max_vertices vertices;
 * returns the new length. Camera subpaths (importance = 0) that escape record a vertex on
 * the infinite emitter, if the scene has one. */
MLT_INLINE uint bdpt_walk(const SceneData* sc, const Pss* ps, Ray ray, float3 beta, float pdf_dir_w,
                          PathVertex* path, uint n, uint max_vertices, int importance,
                          uint dim_bounce, uint rr_depth)
{
    float eta = 1.0f;
    for (uint bounce = 0u; n < max_vertices; ++bounce) {
        PathVertex* prev = &path[n - 1u];
        PathVertex* v = &path[n];
        Hit h = bvh_intersect(sc, &ray, 0);
        v->beta = beta; v->wi = -ray.d; v->delta = 0; v->pdf_rev = 0.0f;
        v->material = 0u; v->uv = (float2)(0.0f);
        if (h.prim == NULL_INDEX) {
            if (importance || sc->env_light == NULL_INDEX) break;
            v->type = VTX_SURFACE; v->infinite = 1; v->on_surface = 0;
            v->light = sc->env_light;
            v->ng = v->ns = ray.d; v->p = prev->p;
            v->pdf_fwd = pdf_dir_w;
            ++n;
            break;
        }
        Surface s = surface_at(sc, &ray, &h);
        v->type = VTX_SURFACE; v->infinite = 0; v->on_surface = 1;
        v->p = s.p; v->ng = s.ng; v->ns = s.ns; v->uv = s.uv;
        v->material = s.material; v->light = s.light;
        v->pdf_fwd = pdf_w_to_area(pdf_dir_w, prev, v);
        ++n;
        if (n >= max_vertices) break;

        float u[BD_BOUNCE_DIMS];
        pss_get_n(ps, dim_bounce + BD_BOUNCE_DIMS * bounce, BD_BOUNCE_DIMS, u);
        __global const Material* m = &sc->materials[s.material];
        float3 wi = frame_to_local(&s.frame, v->wi);
        BsdfSample bs = bsdf_sample_mode(sc, m, s.uv, wi, u[BD_B_LOBE], (float2)(u[BD_B_DIR], u[BD_B_DIR + 1u]),
                                         importance ? MLT_TRANSPORT_IMPORTANCE : MLT_TRANSPORT_RADIANCE);
        if (bs.pdf_w <= 0.0f || max3(bs.weight) <= 0.0f) break;
        float3 wo_w = frame_to_world(&s.frame, bs.wo);
        float pdf_rev_w = 0.0f;
        pdf_dir_w = bs.pdf_w;
        if (bs.delta) {
            /* a delta lobe's densities are its discrete probabilities both ways (see MIS) */
            v->delta = 1;
            pdf_rev_w = bsdf_delta_pdf(sc, m, s.uv, bs.wo, wi);
        } else {
            bsdf_eval(sc, m, s.uv, bs.wo, wi, &pdf_rev_w);
        }
        beta *= bs.weight;
        if (importance) beta *= shading_correction(v, v->wi, wo_w);
        eta *= bs.eta;
        prev->pdf_rev = pdf_w_to_area(pdf_rev_w, v, prev);
        ray.o = ray_offset(s.p, s.ng, wo_w);
        ray.d = wo_w; ray.tmin = 0.0f; ray.tmax = MLT_INF;

        /* Russian roulette as in path.h (from bounce rr_depth, q = min(max(beta) eta^2, 0.95)) */
        float beta_max = max3(beta);
        if (bounce + 1u >= rr_depth) {
            float q = mlt_fmin(beta_max * eta * eta, 0.95f);
            if (!(u[BD_B_RR] < q)) break;
            beta /= q;
        }
        if (!(beta_max > 0.0f) || !is_finite3(beta)) break;
    }
    return n;
}

/* Is the segment between a and b free of occluders, except within distance `clip` of b?
 * Both ends are moved off their surfaces along the geometric normal, toward each other, and
 * the ray aims from one moved end to the other: the ray then crosses neither end's own
 * surface, however grazing (a ray aimed from a moved origin at the unmoved target meets the
 * target's plane eps / |cos| early). b may be an infinite emitter. */
MLT_INLINE int bdpt_visible(const SceneData* sc, const PathVertex* a, const PathVertex* b, float time, float clip)
{
    Ray r;
    float3 d = vertex_dir(a, b);
    r.o = a->on_surface ? ray_offset(a->p, a->ng, d) : a->p;
    r.tmin = 0.0f; r.time = time;
    if (b->infinite) {
        r.d = d;
        r.tmax = MLT_INF;
    } else {
        float3 e = b->on_surface ? ray_offset(b->p, b->ng, -d) : b->p;
        float3 oe = e - r.o;
        float len = mlt_length(oe);
        if (!(len > 0.0f)) return 1;
        r.d = oe / len;
        r.tmax = mlt_fmin(len * (1.0f - 1e-6f), len - clip);
    }
    return bvh_intersect(sc, &r, 1).prim == NULL_INDEX;
}

/* The density with which next-event estimation from x1 picks emitter point x0, over the
 * density of x0 as a light subpath's origin (both per area at x0, pmf included): 1 except
 * for sphere lights, which NEE samples by the cone they subtend (scene/lights.h). */
MLT_INLINE float nee_origin_ratio(const SceneData* sc, const PathVertex* x0, const PathVertex* x1, float time)
{
    if (x0->infinite || !x0->on_surface || x0->light == NULL_INDEX || x1->type != VTX_SURFACE || x1->infinite)
        return 1.0f;
    if (sc->lights[x0->light].type != MLT_LIGHT_SPHERE) return 1.0f;
    float3 d = x0->p - x1->p;
    float d2 = mlt_dot(d, d);
    float pdf_a = area_pdf_w(sc, x0->light, x1->p, x0->p, x0->ng, time) * mlt_fabs(mlt_dot(x0->ng, d)) * mlt_rsqrt(d2) / d2;
    float origin = vertex_pdf_light_origin(sc, x0, time);
    return origin > 0.0f && pdf_a > 0.0f ? pdf_a / origin : 1.0f;
}

/* Reverse area densities of a connection's vertices that the caller already has from its
 * BSDF evaluations (a negative entry: bdpt_mis_weight computes it). */
typedef struct { float pt, ptm, qs, qsm; } MisGiven;

MLT_INLINE MisGiven mis_none(void) { MisGiven g; g.pt = g.ptm = g.qs = g.qsm = -1.0f; return g; }

/* The power heuristic's ratio of the strategy that samples vertex v from the other side to
 * the one that samples it from its own subpath. */
MLT_INLINE float mis_ratio(const PathVertex* v) { return sqr(remap0(v->pdf_rev) / remap0(v->pdf_fwd)); }

/* Is the strategy whose last camera vertex is cam[i] (i >= 1) possible? */
MLT_INLINE int mis_cam_ok(const PathVertex* cam, uint i) { return !cam[i].delta && !cam[i - 1u].delta; }

/* Is strategy s = i possible (not connecting next to a delta vertex; for i = 0, the camera
 * cannot hit a delta-position light, nor a directional one)? */
MLT_INLINE int mis_light_ok(const SceneData* sc, const PathVertex* light, uint i)
{
    int delta_before = i > 0u ? light[i - 1u].delta
                     : (!light[0].on_surface && !light[0].infinite) || light_is_delta_dir(sc, &light[0]);
    return !light[i].delta && !delta_before;
}

/* The sums of the weight's ratios over the vertices a connection leaves alone (Veach's
 * thesis 10.2; SmallVCM carries the same sums as its recursive dVC quantities):
 *   cam[k]   = sum over 1 <= i <= k of [mis_cam_ok(i)] prod_{j = i .. k} mis_ratio(cam[j])
 *   light[k] = sum over 0 <= i <= k of [mis_light_ok(i)] k1(i) prod_{j = i .. k} mis_ratio(light[j])
 * with k1(1) = rho2 (strategy 1's NEE density, see bdpt_mis_weight), else 1. A connection
 * changes the densities of the two vertices next to it on each side only, so its weight
 * needs one entry per side: O(1) per strategy instead of O(s + t). */
typedef struct { float cam[BDPT_CAM_CAP], light[BDPT_LIGHT_CAP]; } MisPrefix;

MLT_INLINE float mis_cam_step(const PathVertex* cam, uint k, float sum)
{
    float a = sum + (mis_cam_ok(cam, k) ? 1.0f : 0.0f);
    return a > 0.0f ? mis_ratio(&cam[k]) * a : 0.0f;
}

MLT_INLINE float mis_light_step(const SceneData* sc, const PathVertex* light, uint k, float sum, float rho2)
{
    float a = sum + (mis_light_ok(sc, light, k) ? (k == 1u ? rho2 : 1.0f) : 0.0f);
    return a > 0.0f ? mis_ratio(&light[k]) * a : 0.0f;
}

/* rho2 of the strategies s >= 2 of a light subpath of nl vertices. */
MLT_INLINE float mis_light_rho2(const SceneData* sc, const PathVertex* light, uint nl, float time)
{
    return nl > 1u ? sqr(nee_origin_ratio(sc, &light[0], &light[1], time)) : 1.0f;
}

MLT_INLINE void mis_prefix(const SceneData* sc, const PathVertex* cam, uint nc, const PathVertex* light, uint nl,
                           float time, MisPrefix* pre)
{
    float sum = 0.0f;
    pre->cam[0] = 0.0f;
    for (uint k = 1u; k < nc; ++k) pre->cam[k] = sum = mis_cam_step(cam, k, sum);
    float rho2 = mis_light_rho2(sc, light, nl, time);
    sum = 0.0f;
    for (uint k = 0u; k < nl; ++k) pre->light[k] = sum = mis_light_step(sc, light, k, sum, rho2);
}

/* Power-heuristic weight of strategy (s, t) for the path made of light[0..s) and
 * cam[0..t) (with light[0] / cam[0] already replaced by the sampled vertex for s = 1 /
 * t = 1). The connection vertices' reverse densities are set for this path and restored.
 * pre: mis_prefix of the subpaths as they were sampled, or 0 (then the sums are taken here). */
MLT_INLINE float bdpt_mis_weight(const SceneData* sc, float4 world, float time,
                                 PathVertex* cam, uint t, PathVertex* light, uint s, MisGiven given,
                                 const MisPrefix* pre)
{
    if (s + t == 2u) return 1.0f;
    PathVertex* pt = &cam[t - 1u];
    PathVertex* ptm = t > 1u ? &cam[t - 2u] : 0;
    PathVertex* qs = s > 0u ? &light[s - 1u] : 0;
    PathVertex* qsm = s > 1u ? &light[s - 2u] : 0;
    float pt_rev = pt->pdf_rev, ptm_rev = ptm ? ptm->pdf_rev : 0.0f;
    float qs_rev = qs ? qs->pdf_rev : 0.0f, qsm_rev = qsm ? qsm->pdf_rev : 0.0f;
    int pt_delta = pt->delta, qs_delta = qs ? qs->delta : 0;
    pt->delta = 0;
    if (qs) qs->delta = 0;
    pt->pdf_rev = given.pt >= 0.0f ? given.pt
                : s > 0u ? vertex_pdf(sc, world, qs, qsm, pt) : vertex_pdf_light_origin(sc, pt, time);
    if (ptm) ptm->pdf_rev = given.ptm >= 0.0f ? given.ptm
                          : s > 0u ? vertex_pdf(sc, world, pt, qs, ptm) : vertex_pdf_light(sc, world, pt, ptm);
    if (qs) qs->pdf_rev = given.qs >= 0.0f ? given.qs : vertex_pdf(sc, world, pt, ptm, qs);
    if (qsm) qsm->pdf_rev = given.qsm >= 0.0f ? given.qsm : vertex_pdf(sc, world, qs, pt, qsm);

    /* the ratios below assume every strategy s' >= 1 starts at x0 with the origin density;
     * strategy 1 really has NEE's: its density is the origin one times rho */
    const PathVertex* x0 = s > 0u ? &light[0] : pt;
    const PathVertex* x1 = s > 1u ? &light[1] : s == 1u ? pt : ptm;
    float rho2 = x1 ? sqr(nee_origin_ratio(sc, x0, x1, time)) : 1.0f;
    float sum = 0.0f;
    /* camera side, the strategies with fewer camera vertices: the one ending at cam[i] has
     * ratio prod_{j = i .. t-1} mis_ratio(cam[j]); only pt and ptm changed */
    if (t > 1u) {
        float r = mis_ratio(pt);
        if (mis_cam_ok(cam, t - 1u)) sum += r * (s == 0u ? rho2 : 1.0f);   /* strategy s + 1 */
        if (t > 2u) {
            r *= mis_ratio(ptm);
            if (mis_cam_ok(cam, t - 2u)) sum += r;
            if (t > 3u) {
                float rest = 0.0f;
                if (pre) rest = pre->cam[t - 3u];
                else for (uint k = 1u; k <= t - 3u; ++k) rest = mis_cam_step(cam, k, rest);
                sum += r * rest;
            }
        }
    }
    /* light side, the strategies with fewer light vertices: strategy i has ratio
     * prod_{j = i .. s-1} mis_ratio(light[j]); only qs and qsm changed */
    if (s > 0u) {
        float r = mis_ratio(qs);
        if (mis_light_ok(sc, light, s - 1u)) sum += r * (s - 1u == 1u ? rho2 : 1.0f);
        if (s > 1u) {
            r *= mis_ratio(qsm);
            if (mis_light_ok(sc, light, s - 2u)) sum += r * (s - 2u == 1u ? rho2 : 1.0f);
            if (s > 2u) {       /* here s >= 3: rho2 is the subpath's own (light[0], light[1]) */
                float rest = 0.0f;
                if (pre) rest = pre->light[s - 3u];
                else for (uint k = 0u; k <= s - 3u; ++k) rest = mis_light_step(sc, light, k, rest, rho2);
                sum += r * rest;
            }
        }
    }
    /* the weight of strategy 1 itself: every other strategy's ratio to it is 1 / rho */
    if (s == 1u) sum /= rho2;

    pt->pdf_rev = pt_rev; pt->delta = pt_delta;
    if (ptm) ptm->pdf_rev = ptm_rev;
    if (qs) { qs->pdf_rev = qs_rev; qs->delta = qs_delta; }
    if (qsm) qsm->pdf_rev = qsm_rev;
    return 1.0f / (1.0f + sum);
}

/* Can a connection be made at surface vertex v (a BSDF with a non-delta part)? */
MLT_INLINE int vertex_connectible(const SceneData* sc, const PathVertex* v)
{
    if (v->type != VTX_SURFACE) return 1;
    return !v->infinite && !bsdf_is_delta(&sc->materials[v->material]);
}

/* Unweighted contribution of strategy (s, t) (times its MIS weight in *w); t = 1: *film
 * receives the film position to splat at; s = 1, when light0_used is given: the emitter
 * vertex it sampled (light[0] is the light subpath's again on return). */
MLT_INLINE float3 bdpt_connect(const SceneData* sc, const Pss* ps, const BdLayout* lay, float4 world, float time,
                               PathVertex* cam, uint t, PathVertex* light, uint s, const MisPrefix* pre,
                               float* w, float2* film, PathVertex* light0_used)
{
    float3 L = (float3)(0.0f);
    *w = 0.0f;
    if (s == 0u) {
        PathVertex* pt = &cam[t - 1u];
        if (!vertex_is_light(pt)) return L;
        if (pt->infinite) {
            float pdf_w;
            L = pt->beta * infinite_eval(sc, pt->light, pt->ng, &pdf_w);
        } else {
            L = pt->beta * area_emitted(sc, pt->light, pt->ns, pt->wi);
        }
        if (max3(L) <= 0.0f) return L;
        *w = bdpt_mis_weight(sc, world, time, cam, t, light, s, mis_none(), pre);
        return L;
    }
    if (t == 1u) {
        PathVertex* qs = &light[s - 1u];
        if (!vertex_connectible(sc, qs) || qs->type != VTX_SURFACE) return L;
        CameraSample cs;
        float u[2];
        pss_get_n(ps, lay->conn_lens + BD_LENS_DIMS * (s - 1u), BD_LENS_DIMS, u);
        if (!camera_sample_wi(sc->cam, qs->p, (float2)(u[0], u[1]), &cs)) return L;
        PathVertex saved = cam[0];
        PathVertex* c0 = &cam[0];
        c0->p = cs.p_lens;
        c0->beta = (float3)(cs.we / cs.pdf_w);
        float fwd_w, rev_w;
        L = qs->beta * vertex_f_pdfs(sc, qs, qs->wi, cs.wi, 1, &fwd_w, &rev_w) * c0->beta * mlt_fabs(mlt_dot(cs.wi, qs->ns));
        /* what lies nearer to the lens than near_clip is invisible to the camera */
        float clip = sc->cam->near_clip / mlt_fabs(mlt_dot(cs.wi, garr3(sc->cam->axis_z)));
        if (max3(L) > 0.0f && bdpt_visible(sc, qs, c0, time, clip)) {
            MisGiven g = mis_none();
            g.pt = pdf_w_to_area(fwd_w, qs, c0);
            if (s > 1u) g.qsm = pdf_w_to_area(rev_w, qs, &light[s - 2u]);
            *w = bdpt_mis_weight(sc, world, time, cam, t, light, s, g, pre);
            *film = cs.film;
        } else {
            L = (float3)(0.0f);
        }
        cam[0] = saved;
        return L;
    }
    PathVertex* pt = &cam[t - 1u];
    if (!vertex_connectible(sc, pt)) return L;
    if (s == 1u) {
        float u[3];
        pss_get_n(ps, lay->conn_nee + BD_NEE_DIMS * (t - 1u), BD_NEE_DIMS, u);
        LightSample ls = light_sample(sc, pt->p, time, u[0], (float2)(u[1], u[2]));
        if (!(ls.pdf_w > 0.0f) || !(max3(ls.Li) > 0.0f)) return L;
        PathVertex saved = light[0];
        PathVertex* q = &light[0];
        q->type = VTX_LIGHT; q->light = ls.light; q->delta = 0;   /* a point light is a delta
                                          position, not a delta lobe: on_surface = 0 says it */
        q->infinite = light_is_infinite(sc, ls.light);
        q->on_surface = !q->infinite && !ls.delta;
        q->p = ls.p;
        q->ng = q->ns = q->infinite ? ls.dir : ls.n;
        q->beta = ls.Li / ls.pdf_w;
        q->pdf_rev = 0.0f;
        q->pdf_fwd = vertex_pdf_light_origin(sc, q, time);
        float fwd_w, rev_w;
        L = pt->beta * vertex_f_pdfs(sc, pt, pt->wi, ls.dir, 0, &fwd_w, &rev_w) * q->beta * mlt_fabs(mlt_dot(ls.dir, pt->ns));
        /* a ray grazing a sphere light's silhouette can meet the sphere slightly before the
         * sample (float error of the near root ~ sqrt(eps) r): stop 1e-3 of the way short,
         * as Mitsuba 3's ShadowEpsilon does and path.h does for spheres */
        float clip = sc->lights[ls.light].type == MLT_LIGHT_SPHERE ? 1e-3f * ls.dist : 0.0f;
        if (max3(L) > 0.0f && bdpt_visible(sc, pt, q, time, clip)) {
            MisGiven g = mis_none();
            g.qs = pdf_w_to_area(fwd_w, pt, q);
            g.ptm = pdf_w_to_area(rev_w, pt, &cam[t - 2u]);
            *w = bdpt_mis_weight(sc, world, time, cam, t, light, s, g, pre);
        } else {
            L = (float3)(0.0f);
        }
        if (light0_used) *light0_used = *q;
        light[0] = saved;
        return L;
    }
    PathVertex* qs = &light[s - 1u];
    if (!vertex_connectible(sc, qs) || qs->type != VTX_SURFACE) return L;
    float3 d = qs->p - pt->p;
    float d2 = mlt_dot(d, d);
    if (!(d2 > 0.0f)) return L;
    float3 w_pq = d * mlt_rsqrt(d2);
    float g = mlt_fabs(mlt_dot(pt->ns, w_pq)) * mlt_fabs(mlt_dot(qs->ns, w_pq)) / d2;
    float q_fwd_w, q_rev_w, p_fwd_w, p_rev_w;
    L = qs->beta * vertex_f_pdfs(sc, qs, qs->wi, -w_pq, 1, &q_fwd_w, &q_rev_w)
      * vertex_f_pdfs(sc, pt, pt->wi, w_pq, 0, &p_fwd_w, &p_rev_w) * pt->beta * g;
    if (max3(L) > 0.0f && bdpt_visible(sc, qs, pt, time, 0.0f)) {
        MisGiven m;
        m.pt = pdf_w_to_area(q_fwd_w, qs, pt);
        m.qsm = pdf_w_to_area(q_rev_w, qs, &light[s - 2u]);
        m.qs = pdf_w_to_area(p_fwd_w, pt, qs);
        m.ptm = pdf_w_to_area(p_rev_w, pt, &cam[t - 2u]);
        *w = bdpt_mis_weight(sc, world, time, cam, t, light, s, m, pre);
    } else {
        L = (float3)(0.0f);
    }
    return L;
}

/* The camera subpath from a film position; returns its length (>= 1). */
MLT_INLINE uint bdpt_camera_subpath(const SceneData* sc, const Pss* ps, const BdLayout* lay, float2 film,
                                    float2 u_lens, float time, uint max_depth, uint rr_depth, PathVertex* cam)
{
    Ray r = camera_ray(sc->cam, film, u_lens, time);
    PathVertex* c0 = &cam[0];
    c0->type = VTX_CAMERA; c0->p = r.o; c0->ng = c0->ns = garr3(sc->cam->axis_z);
    c0->wi = (float3)(0.0f); c0->beta = (float3)(1.0f); c0->pdf_fwd = 1.0f; c0->pdf_rev = 0.0f;
    c0->uv = (float2)(0.0f); c0->material = 0u; c0->light = NULL_INDEX;
    c0->delta = 0; c0->infinite = 0; c0->on_surface = 0;
    uint cap = min(max_depth + 1u, (uint)BDPT_CAM_CAP);
    return bdpt_walk(sc, ps, r, (float3)(1.0f), camera_pdf_dir_w(sc->cam, r.o, r.d), cam, 1u, cap, 0,
                     lay->cam_bounce, rr_depth);
}

/* The light subpath; returns its length (0 when the emitter sample carries nothing). */
MLT_INLINE uint bdpt_light_subpath(const SceneData* sc, const Pss* ps, const BdLayout* lay, float4 world,
                                   float time, uint max_depth, uint rr_depth, PathVertex* light)
{
    float u[BD_LIGHT_DIMS];
    pss_get_n(ps, lay->light_base, BD_LIGHT_DIMS, u);
    EmissionSample es = light_sample_emission(sc, time, world, u[BD_L_SEL], (float2)(u[BD_L_POS], u[BD_L_POS + 1u]),
                                              (float2)(u[BD_L_DIR], u[BD_L_DIR + 1u]));
    if (!(es.pdf_pos > 0.0f) || !(es.pdf_dir > 0.0f) || !(max3(es.Le) > 0.0f)) return 0u;
    PathVertex* q = &light[0];
    q->type = VTX_LIGHT; q->light = es.light; q->p = es.p;
    q->ng = q->ns = es.infinite ? -es.d : es.n_e;
    q->wi = (float3)(0.0f); q->beta = es.Le / es.pdf_pos;
    q->pdf_fwd = es.infinite ? es.pdf_dir : es.pdf_pos; q->pdf_rev = 0.0f;
    q->uv = (float2)(0.0f); q->material = 0u;
    q->delta = 0; q->infinite = es.infinite; q->on_surface = !es.delta_pos && !es.infinite;
    float cos_e = (es.delta_pos || es.infinite) ? 1.0f : mlt_fabs(mlt_dot(es.n_e, es.d));
    float3 beta = es.Le * (cos_e / (es.pdf_pos * es.pdf_dir));
    Ray r;
    r.o = q->on_surface ? ray_offset(es.p, es.n_e, es.d) : es.p;
    r.d = es.d; r.tmin = 0.0f; r.tmax = MLT_INF; r.time = time;
    uint cap = min(max_depth, (uint)BDPT_LIGHT_CAP);
    uint n = bdpt_walk(sc, ps, r, beta, es.pdf_dir, light, 1u, cap, 1, lay->light_bounce, rr_depth);
    /* rays of an infinite emitter start on a disk: light[1] was reached with the disk's
     * positional density, per area perpendicular to the ray */
    if (es.infinite && n > 1u) light[1].pdf_fwd = es.pdf_pos * mlt_fabs(mlt_dot(light[1].ng, es.d));
    return n;
}

#endif
