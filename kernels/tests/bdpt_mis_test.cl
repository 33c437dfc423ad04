/* BDPT's MIS weights of one path sum to 1 over the strategies that can sample it
 * (kernels/integrators/bdpt.h). Work-item i samples a camera subpath of k segments as
 * bdpt_camera_subpath does (no Russian roulette); where it ends on an emitter that emits
 * toward it, that path x_0 .. x_k is read as every strategy (s, t = k + 1 - s) would have
 * it: the camera subpath x_0 .. x_{t-1} as sampled, the light subpath x_k .. x_t with its
 * densities taken from the path alone (emission density, then each vertex's BSDF density
 * toward the next: the delta lobe's probability where the camera sampled a delta lobe,
 * the non-delta part's density elsewhere), and the connection's densities computed as
 * bdpt_connect computes them (vertex_f_pdfs; t = 1 with a pinhole lens at x_0). A strategy
 * takes part when neither vertex beside its connection had a delta lobe sampled.
 * With -D MLT_BDPT_MANIFOLD_NEE (kernels/integrators/bdpt_manifold.h) every weight is
 * reweighed as bdpt_sample.h does (bdmf_reweigh, the light subpath read by bdmf_light_init)
 * and the manifold strategy from each camera vertex x_{t-1} (t = 2 .. k - 1) toward x_k is
 * solved (bdmf_connect_to): where its path is this one (the same segments, every chain
 * vertex within 1e-3 of its edge's length of the path's) its weight joins the sums.
 * out, per work-item (BMT_NOUT floats): valid, sum of the weights (with mis_prefix),
 * sum (without), the number of BDPT strategies, the delta mask of x_1 .. x_{k-1} (bit
 * i - 1), the BSDF type of x_1 .. x_3 (-1 beyond k - 1), then w_s for s = 0 ..
 * MLT_BDPT_MAX_DEPTH (0 where s does not take part), then 1 where the manifold strategy
 * makes the path (else 0), and its weight. */
#include "common/portable.h"
#include "common/types.h"
#include "common/rng.h"
#include "common/math.h"
#include "common/sampling.h"
#include "geometry/scene_data.h"
#include "geometry/ray.h"
#include "geometry/triangle.h"
#include "geometry/sphere.h"
#include "geometry/bvh.h"
#include "scene/surface.h"
#include "scene/camera.h"
#include "scene/lights.h"
#include "scene/emission.h"
#include "scene/texture.h"
#include "scene/bsdf.h"
#include "integrators/pss.h"
#include "common/splat.h"
#include "integrators/bdpt.h"
#ifdef MLT_BDPT_MANIFOLD_NEE
#include "integrators/path_split_vertex.h"
#include "integrators/manifold.h"
#include "integrators/bdpt_manifold.h"
#endif

#define BMT_HEAD 8u
#define BMT_NOUT (BMT_HEAD + MLT_BDPT_MAX_DEPTH + 3u)

/* Area density at `next` of sampling it from surface vertex v reached from prev: the
 * delta lobe's probability (bsdf_delta_pdf) where v's lobe is a delta, else vertex_pdf. */
MLT_INLINE float bmt_pdf(const SceneData* sc, float4 world, const PathVertex* v, const PathVertex* prev,
                         const PathVertex* next)
{
    if (!v->delta) return vertex_pdf(sc, world, v, prev, next);
    Frame fr = frame_from_normal(v->ns);
    float p = bsdf_delta_pdf(sc, &sc->materials[v->material], v->uv, frame_to_local(&fr, vertex_dir(v, prev)),
                             frame_to_local(&fr, vertex_dir(v, next)));
    return pdf_w_to_area(p, v, next);
}

/* Weight of strategy s for the path cam[0 .. k] (light: its light subpath L[0 .. k)) */
MLT_INLINE float bmt_weight(const SceneData* sc, float4 world, float time, PathVertex* cam, uint k,
                            PathVertex* light, uint s, const MisPrefix* pre)
{
    uint t = k + 1u - s;
    if (s == 0u) return bdpt_mis_weight(sc, world, time, cam, t, light, 0u, mis_none(), pre);
    MisGiven g = mis_none();
    float fwd_w, rev_w;
    if (t == 1u) {                        /* light vertex s - 1 seen by the pinhole at x_0 */
        PathVertex* qs = &light[s - 1u];
        vertex_f_pdfs(sc, qs, qs->wi, vertex_dir(qs, &cam[0]), 1, &fwd_w, &rev_w);
        g.pt = pdf_w_to_area(fwd_w, qs, &cam[0]);
        g.qsm = pdf_w_to_area(rev_w, qs, &light[s - 2u]);
    } else if (s == 1u) {                 /* next-event estimation from x_{t-1} */
        PathVertex* pt = &cam[t - 1u];
        vertex_f_pdfs(sc, pt, pt->wi, vertex_dir(pt, &light[0]), 0, &fwd_w, &rev_w);
        g.qs = pdf_w_to_area(fwd_w, pt, &light[0]);
        g.ptm = pdf_w_to_area(rev_w, pt, &cam[t - 2u]);
    } else {
        PathVertex* pt = &cam[t - 1u];
        PathVertex* qs = &light[s - 1u];
        float3 w_pq = vertex_dir(pt, qs);
        float q_fwd, q_rev;
        vertex_f_pdfs(sc, qs, qs->wi, -w_pq, 1, &q_fwd, &q_rev);
        vertex_f_pdfs(sc, pt, pt->wi, w_pq, 0, &fwd_w, &rev_w);
        g.pt = pdf_w_to_area(q_fwd, qs, pt);
        g.qsm = pdf_w_to_area(q_rev, qs, &light[s - 2u]);
        g.qs = pdf_w_to_area(fwd_w, pt, qs);
        g.ptm = pdf_w_to_area(rev_w, pt, &cam[t - 2u]);
    }
    return bdpt_mis_weight(sc, world, time, cam, t, light, s, g, pre);
}

__kernel void bdpt_mis_test(MLT_KARGS_bdpt_mis_test)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    SceneData sc; MLT_SCENE_INIT(sc);
    __global float* o = out + (size_t)BMT_NOUT * gid;
    for (uint j = 0u; j < BMT_NOUT; ++j) o[j] = 0.0f;
    if (k < 2u || k > (uint)MLT_BDPT_MAX_DEPTH) return;
    Pss ps = pss_independent(key, gid, 0u);
    BdLayout lay = bd_layout(BD_FIXED_DIMS, BDPT_CAM_CAP, BDPT_LIGHT_CAP);
    float u[BD_FIXED_DIMS];
    pss_get_n(&ps, BD_FILM_X, BD_FIXED_DIMS, u);
    float2 film = (float2)(u[BD_FILM_X] * (float)sc.cam->width, u[BD_FILM_X + 1u] * (float)sc.cam->height);
    float time = u[BD_TIME];
    PathVertex cam[BDPT_CAM_CAP];
    PathVertex light[BDPT_LIGHT_CAP];
    uint nc = bdpt_camera_subpath(&sc, &ps, &lay, film, (float2)(u[BD_LENS_U], u[BD_LENS_U + 1u]), time, k,
                                  0xffffffffu, cam);
    PathVertex* e = &cam[k];
    if (nc != k + 1u || e->light == NULL_INDEX || e->infinite) return;
    if (!(max3(area_emitted(&sc, e->light, e->ns, e->wi)) > 0.0f)) return;

    /* the light subpath x_k .. x_1 */
    for (uint j = 0u; j < k; ++j) {
        PathVertex* v = &light[j];
        *v = cam[k - j];
        v->pdf_rev = 0.0f;
        if (j == 0u) {
            v->type = VTX_LIGHT; v->delta = 0; v->wi = (float3)(0.0f);
            v->ng = v->ns = emitting_normal(e->ng, e->ns);
            v->pdf_fwd = vertex_pdf_light_origin(&sc, v, time);
        } else {
            v->wi = vertex_dir(v, &light[j - 1u]);
            v->pdf_fwd = j == 1u ? vertex_pdf_light(&sc, world, &light[0], v)
                                 : bmt_pdf(&sc, world, &light[j - 1u], &light[j - 2u], v);
        }
    }
    /* reverse densities: light[j] from the camera side (x_0 is cam[0]) */
    for (uint j = 0u; j < k; ++j) {
        PathVertex* from = j + 1u < k ? &light[j + 1u] : &cam[0];
        PathVertex* before = j + 2u < k ? &light[j + 2u] : j + 2u == k ? &cam[0] : 0;
        light[j].pdf_rev = from->type == VTX_CAMERA ? vertex_pdf(&sc, world, from, from, &light[j])
                                                    : bmt_pdf(&sc, world, from, before, &light[j]);
    }
    MisPrefix pre;
    mis_prefix(&sc, cam, nc, light, k, time, &pre);
#ifdef MLT_BDPT_MANIFOLD_NEE
    BdmfLight bml;
    bdmf_light_init(&sc, light, k, time, &bml);
#endif
    float sum = 0.0f, sum0 = 0.0f, n_strat = 0.0f;
    for (uint s = 0u; s <= k; ++s) {
        uint t = k + 1u - s;
        int ok = s == 0u || ((t == 1u || !cam[t - 1u].delta) && !light[s - 1u].delta &&
                             (t == 1u || vertex_connectible(&sc, &cam[t - 1u])) &&
                             (s == 1u || vertex_connectible(&sc, &light[s - 1u])));
        if (!ok) continue;
        float w = bmt_weight(&sc, world, time, cam, k, light, s, &pre);
        float w0 = bmt_weight(&sc, world, time, cam, k, light, s, 0);
#ifdef MLT_BDPT_MANIFOLD_NEE
        w = bdmf_reweigh(&sc, &ps, &lay, world, time, cam, t, light, s, &bml, (uint)MLT_BDPT_MAX_DEPTH, w);
        w0 = bdmf_reweigh(&sc, &ps, &lay, world, time, cam, t, light, s, &bml, (uint)MLT_BDPT_MAX_DEPTH, w0);
#endif
        sum += w;
        sum0 += w0;
        n_strat += 1.0f;
        o[BMT_HEAD + s] = w;
    }
#ifdef MLT_BDPT_MANIFOLD_NEE
    for (uint t = 2u; t + 1u <= k; ++t) {
        MfChain ch;
        float wm;
        uint segments;
        bdmf_connect_to(&sc, world, time, cam, t, light, (uint)MLT_BDPT_MAX_DEPTH, e->p, emitting_normal(e->ng, e->ns),
                        e->light, &ch, &wm, &segments);
        int same = segments == k && ch.k == (int)(k - t);
        for (int i = 0; same && i < ch.k; ++i) {
            const PathVertex* v = &cam[t + (uint)i];
            same = mlt_length(ch.v[i].p - v->p) < 1e-3f * mlt_length(v->p - cam[t + (uint)i - 1u].p);
        }
        if (!same) continue;
        o[BMT_NOUT - 2u] = 1.0f;
        o[BMT_NOUT - 1u] = wm;
        sum += wm;
        sum0 += wm;
    }
#endif
    uint mask = 0u;
    for (uint i = 1u; i < k; ++i) mask |= cam[i].delta ? 1u << (i - 1u) : 0u;
    o[0] = 1.0f; o[1] = sum; o[2] = sum0; o[3] = n_strat; o[4] = (float)mask;
    for (uint i = 1u; i <= 3u; ++i) o[4u + i] = i < k ? (float)sc.materials[cam[i].material].type : -1.0f;
}
