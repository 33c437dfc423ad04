/* The vertex kind of mlt's split of path space with -D MLT_SPLIT_DIRECT_MNEE
 * (integrators/path_space_split.h path_direct_only: the paths E S* D T* L), apart from
 * PathVertex: the side pass's path tracer (integrators/mlt_side.cl) tests its vertices with it
 * as they are sampled. Needs scene/bsdf.h. */
#ifndef MLT_PATH_SPLIT_VERTEX_H
#define MLT_PATH_SPLIT_VERTEX_H

/* Is a vertex of material m at which a delta lobe was sampled (delta), its neighbours on the
 * sides c_prev, c_next of its shading normal (the directions' dot products with it), a
 * refraction on a smooth dielectric of IOR != 1: the T of E S* D T* L, the kind of vertex
 * manifold next-event estimation builds its chains of (integrators/manifold.h mf_seed)? */
MLT_INLINE int path_split_refraction(__global const Material* m, int delta, float c_prev, float c_next)
{
    return delta && m->type == MLT_BSDF_DIELECTRIC && m->ior != 1.0f && c_prev * c_next < 0.0f;
}

#endif
