/* Path vertices in global memory: the private PathVertex of integrators/bdpt.h packed into
 * PathVertexStore (declared in mltcl/device/layout.py: 4-byte words only) and stored at a
 * slot with a stride, so that one layout serves both memory orders (as the PSS state does):
 *   vertex-major (AoS, CPUs):  word j of slot s at  s * MLT_PATH_VERTEX_WORDS + j  (stride 1)
 *   word-major (SoA, GPUs):    word j of slot s at  j * n_slots + s               (stride n_slots)
 * i.e. word j at base + j * stride, with base = s * WORDS (AoS) or s (SoA). Path-space MLT
 * keeps its chains' current and proposed paths this way. */
#ifndef MLT_PATH_VERTEX_H
#define MLT_PATH_VERTEX_H

/* MLT_PATH_VERTEX_WORDS: common/types.h */
#define MLT_PV_DELTA      1u
#define MLT_PV_INFINITE   2u
#define MLT_PV_ON_SURFACE 4u

MLT_INLINE void pv_put3(float* w, float3 v) { w[0] = v.x; w[1] = v.y; w[2] = v.z; }

MLT_INLINE PathVertexStore path_vertex_pack(const PathVertex* v)
{
    PathVertexStore q;
    pv_put3(q.p, v->p); pv_put3(q.ng, v->ng); pv_put3(q.ns, v->ns); pv_put3(q.wi, v->wi); pv_put3(q.beta, v->beta);
    q.pdf_fwd = v->pdf_fwd; q.pdf_rev = v->pdf_rev; q.uv[0] = v->uv.x; q.uv[1] = v->uv.y;
    q.type = v->type; q.material = v->material; q.light = v->light;
    q.flags = (v->delta ? MLT_PV_DELTA : 0u) | (v->infinite ? MLT_PV_INFINITE : 0u) |
              (v->on_surface ? MLT_PV_ON_SURFACE : 0u);
    q._pad = 0u;
    return q;
}

MLT_INLINE PathVertex path_vertex_unpack(const PathVertexStore* q)
{
    PathVertex v;
    v.p = arr3(q->p); v.ng = arr3(q->ng); v.ns = arr3(q->ns); v.wi = arr3(q->wi); v.beta = arr3(q->beta);
    v.pdf_fwd = q->pdf_fwd; v.pdf_rev = q->pdf_rev; v.uv = (float2)(q->uv[0], q->uv[1]);
    v.type = q->type; v.material = q->material; v.light = q->light;
    v.delta = (q->flags & MLT_PV_DELTA) != 0u; v.infinite = (q->flags & MLT_PV_INFINITE) != 0u;
    v.on_surface = (q->flags & MLT_PV_ON_SURFACE) != 0u;
    return v;
}

/* the words of a packed vertex (a union: C99's way to read one type's bytes as another) */
typedef union { PathVertexStore s; uint w[MLT_PATH_VERTEX_WORDS]; } PathVertexWords;

MLT_INLINE void path_vertex_store(__global uint* buf, size_t base, size_t stride, const PathVertex* v)
{
    PathVertexWords q;
    q.s = path_vertex_pack(v);
    for (uint j = 0u; j < MLT_PATH_VERTEX_WORDS; ++j) buf[base + j * stride] = q.w[j];
}

MLT_INLINE PathVertex path_vertex_load(__global const uint* buf, size_t base, size_t stride)
{
    PathVertexWords q;
    for (uint j = 0u; j < MLT_PATH_VERTEX_WORDS; ++j) q.w[j] = buf[base + j * stride];
    return path_vertex_unpack(&q.s);
}

#endif
