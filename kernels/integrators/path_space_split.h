/* mlt's split of path space between its chains and its side pass (the path tracer,
 * integrators/mlt_side.cl): the chains leave out the paths E S+ L (path_specular_only), with
 * -D MLT_SPLIT_DIRECT also the paths E S* D L (path_direct_only: direct lighting at the
 * first non-delta vertex; with -D MLT_SPLIT_DIRECT_MNEE E S* D T* L, T a refraction on a
 * smooth dielectric, up to MLT_MANIFOLD_MAX of them: what manifold next-event estimation
 * builds from D; with -D MLT_SPLIT_DIRECT_SOLVED only those it makes, path_mnee_solves), and
 * take the share h of the paths with a short edge before a delta vertex (path_short_edge_h);
 * the side pass renders the rest. Both sides and the chains' b (mlt_side.cl
 * bdpt_length_weight) use these. Needs PathVertex (integrators/bdpt.h) and what
 * integrators/manifold.h needs. */
#ifndef MLT_PATH_SPACE_SPLIT_H
#define MLT_PATH_SPACE_SPLIT_H

#include "integrators/path_split_vertex.h"
/* (the program's first include of manifold.h is its only one: outside the #ifdef below) */
#include "integrators/manifold.h"

/* Does the path z[0 .. n) in camera order (z[n - 1] on an emitter) reach the emitter through
 * delta events alone (E S+ L: every interior vertex a delta event)? mlt's chains leave these
 * paths out (integrators/path_space_mutations.h path_space_eval; b too: mlt_side.cl's
 * bdpt_length_weight); the path tracer renders them apart with E L (integrators/mlt_side.cl). */
MLT_INLINE int path_specular_only(const PathVertex* z, uint n)
{
    for (uint i = 1u; i + 1u < n; ++i)
        if (!z[i].delta) return 0;
    return n >= 3u;
}

/* mlt's split of path space at short edges. Where a path's first edge between two
 * non-delta vertices a, b (the camera's left out; an emitter end counts when it is on a
 * surface) is followed by a delta vertex (a b S ...), its length d gives the chains' share
 * h = smoothstep(d / d0) of the path (common/math.h short_edge_h; h = 1 for every other
 * path), and the path tracer renders the rest, 1 - h (integrators/mlt_side.cl). f carries
 * 1 / d^2 on that edge: where two walls meet, the camera sees points whose next vertex is
 * millimetres away across the corner. A chain can leave such a path only by sampling a new
 * b from a (BSDF sampling, whose density carries the same 1 / d^2), and the bidirectional
 * mutation then reconnects b to the vertex after it, which a delta vertex rules out: the
 * whole specular tail to the light must be found again, and chains stayed for thousands of
 * mutations on one pixel (glass-enclosed: E S S D D S L, the lamp in its glass ball). h ~ 3
 * d^2 / d0^2 keeps the chains' f h bounded there; the path tracer's BSDF sampling renders
 * f (1 - h) well. */
MLT_INLINE int path_vertex_non_delta(const PathVertex* v, int pinned)
{
    return pinned ? (v->on_surface && !v->infinite) : !v->delta;
}

/* Vertex k of the path cam[0 .. t) followed by light[s - 1] .. light[0]; *pinned: an
 * endpoint or a connection vertex (evaluated, not sampled: path_vertex_non_delta). */
MLT_INLINE const PathVertex* path_vertex_at(const PathVertex* cam, uint t, const PathVertex* light, uint s, uint k,
                                            int* pinned)
{
    uint n = s + t;
    *pinned = k + 1u == n || (s > 0u && (k + 1u == t || k == t));
    return k < t ? &cam[k] : &light[n - 1u - k];
}

/* Is vertex k (0 < k < n - 1) of the path cam[0 .. t) followed by light[s - 1] .. light[0]
 * a sampled (not pinned) surface vertex that is a refraction of path_split_refraction's kind? */
MLT_INLINE int path_vertex_refraction(const SceneData* sc, const PathVertex* cam, uint t, const PathVertex* light,
                                      uint s, uint k)
{
    int pinned, pa, pb;
    const PathVertex* v = path_vertex_at(cam, t, light, s, k, &pinned);
    if (pinned || v->type != VTX_SURFACE || v->infinite) return 0;
    const PathVertex* a = path_vertex_at(cam, t, light, s, k - 1u, &pa);
    const PathVertex* b = path_vertex_at(cam, t, light, s, k + 1u, &pb);
    return path_split_refraction(&sc->materials[v->material], v->delta, mlt_dot(vertex_dir(v, a), v->ns),
                                 mlt_dot(vertex_dir(v, b), v->ns));
}

#ifdef MLT_SPLIT_DIRECT_SOLVED
/* Does manifold next-event estimation from D, vertex k of the path cam[0 .. t) followed by
 * light[s - 1] .. light[0], its refractions k + 1 .. n - 2, make the path: the emitter end y
 * on an area light, D on y's emitting side (mnee_front), and the solve from (D, y), run as
 * the side pass's path tracer runs it (manifold.h mnee_bsdf_weight: D's seed-lifting side
 * mnee_lift_normal, mnee_k_max of D's depth k - 1 within MLT_BDPT_MAX_DEPTH, the sample's
 * time), gives back the path's vertices (within MF_SAME_TOL of an edge)? A function of the
 * path alone. */
MLT_INLINE int path_mnee_solves(const SceneData* sc, float time, const PathVertex* cam, uint t, const PathVertex* light,
                                uint s, uint k)
{
    uint n = s + t;
    int pa, pd, py;
    const PathVertex* a = path_vertex_at(cam, t, light, s, k - 1u, &pa);
    const PathVertex* d = path_vertex_at(cam, t, light, s, k, &pd);
    const PathVertex* y = path_vertex_at(cam, t, light, s, n - 1u, &py);
    if (y->infinite || !y->on_surface || y->light == NULL_INDEX || d->type != VTX_SURFACE) return 0;
    float3 n_y = y->type == VTX_LIGHT ? y->ng : emitting_normal(y->ng, y->ns);
    if (!mnee_front(d->p, y->p, n_y)) return 0;
    float3 nl = mnee_lift_side(&sc->materials[d->material], d->ng, a->p - d->p);
    int kt = (int)(n - 2u - k);
    float3 p[MLT_MANIFOLD_MAX];
    for (int i = 0; i < kt && i < (int)MLT_MANIFOLD_MAX; ++i) {
        int pv;
        p[i] = path_vertex_at(cam, t, light, s, k + 1u + (uint)i, &pv)->p;
    }
    MfChain ch;
    float J;
    return mf_connect_lift(sc, d->p, d->ng, nl, y->p, y->ng, time, mnee_k_max(k - 1u, MLT_BDPT_MAX_DEPTH), 0, 0, &ch, &J)
           && mf_chain_is(&ch, d->p, p, kt);
}
#endif

/* Is the path cam[0 .. t) followed by light[s - 1] .. light[0] (s = 0: cam alone, ending on
 * an emitter) E S* D L: its first non-delta vertex after the camera (path_vertex_non_delta)
 * the one before the emitter end? With -D MLT_SPLIT_DIRECT_MNEE E S* D T* L: the vertices
 * between D and the emitter end, at most MLT_MANIFOLD_MAX, refractions
 * (path_vertex_refraction); with -D MLT_SPLIT_DIRECT_SOLVED too, where there is a T, only
 * the paths manifold next-event estimation from D makes (path_mnee_solves). With
 * -D MLT_SPLIT_DIRECT the chains leave these paths out (direct lighting, which the path
 * tracer's next-event estimation, manifold or not, renders well) and the side pass renders
 * them (integrators/mlt_side.cl). time: the path's. */
MLT_INLINE int path_direct_only(const SceneData* sc, float time, const PathVertex* cam, uint t, const PathVertex* light,
                                uint s)
{
    uint n = s + t;
    for (uint k = 1u; k + 1u < n; ++k) {
        int pinned;
        const PathVertex* v = path_vertex_at(cam, t, light, s, k, &pinned);
        if (path_vertex_non_delta(v, pinned)) {
#ifdef MLT_SPLIT_DIRECT_MNEE
            if (n - 2u - k > MLT_MANIFOLD_MAX) return 0;
            for (uint j = k + 1u; j + 1u < n; ++j)
                if (!path_vertex_refraction(sc, cam, t, light, s, j)) return 0;
#ifdef MLT_SPLIT_DIRECT_SOLVED
            return k + 2u == n || path_mnee_solves(sc, time, cam, t, light, s, k);
#else
            (void)time;
            return 1;
#endif
#else
            (void)sc; (void)time;
            return k + 2u == n;
#endif
        }
    }
    return 0;
}

/* Is the path left out of the chains (and their b and bootstrap) for the side pass: E S+ L,
 * and E S* D L (E S* D T* L) with -D MLT_SPLIT_DIRECT? Same arguments as path_direct_only. */
MLT_INLINE int path_side_only(const SceneData* sc, float time, const PathVertex* cam, uint t, const PathVertex* light,
                              uint s)
{
    if (s == 0u && path_specular_only(cam, t)) return 1;
#ifdef MLT_SPLIT_DIRECT
    return path_direct_only(sc, time, cam, t, light, s);
#else
    (void)sc; (void)time; (void)light;
    return 0;
#endif
}

/* h of the path cam[0 .. t) followed by light[s - 1] .. light[0] (s = 0: cam alone, ending
 * on an emitter; t = 1: light tracing), d0 > 0. */
MLT_INLINE float path_short_edge_h(const PathVertex* cam, uint t, const PathVertex* light, uint s, float d0)
{
    uint n = s + t;
    for (uint k = 1u; k + 1u < n; ++k) {
        int pa, pb, pc;
        const PathVertex* a = path_vertex_at(cam, t, light, s, k, &pa);
        const PathVertex* b = path_vertex_at(cam, t, light, s, k + 1u, &pb);
        if (!path_vertex_non_delta(a, pa) || !path_vertex_non_delta(b, pb)) continue;
        if (k + 2u >= n) return 1.0f;                            /* b is the emitter end */
        const PathVertex* c = path_vertex_at(cam, t, light, s, k + 2u, &pc);
        return path_vertex_non_delta(c, pc) ? 1.0f : short_edge_h(mlt_length(b->p - a->p), d0);
    }
    return 1.0f;
}

#endif
