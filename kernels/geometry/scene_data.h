/* The packed scene as seen by kernels: a private struct of pointers into global buffers.
 * Kernels take MLT_SCENE_PARAMS and call scene_init() with MLT_SCENE_ARGS. Buffer order is
 * mirrored by mltcl/compile.py (PackedScene.BUFFERS) and must stay in sync with it. */
#ifndef MLT_SCENE_DATA_H
#define MLT_SCENE_DATA_H

#define MLT_TRI_HAS_NORMALS 1u
#define MLT_TRI_HAS_UV      2u
#define MLT_PRIM_MOVING     4u
#define MLT_SPHERE_FLIP     8u

/* -D MLT_HAS_MOTION=0 (set by the host for static scenes) drops the per-triangle motion test */
#ifndef MLT_HAS_MOTION
#define MLT_HAS_MOTION 1
#endif

/* -D MLT_BVH_WIDTH: 2 = binary BvhNode tree (geometry/bvh.h), 4 or 8 = wide BvhNode4 /
 * BvhNode8 tree with TriBlock leaves (geometry/bvh_wide.h). The host packs the scene for
 * one width (PackedScene.bvh_width) and always passes the matching -D. */
#ifndef MLT_BVH_WIDTH
#define MLT_BVH_WIDTH 8
#endif
#if MLT_BVH_WIDTH == 2
typedef BvhNode MltBvhNode;
#elif MLT_BVH_WIDTH == 4
typedef BvhNode4 MltBvhNode;
#elif MLT_BVH_WIDTH == 8
typedef BvhNode8 MltBvhNode;
#else
#error "MLT_BVH_WIDTH must be 2, 4 or 8"
#endif

typedef struct {
    __global const float* pos0;        /* 9 * n_tris: each triangle's 3 vertices at shutter open */
    __global const float* pos1;        /* 9 * n_tris at shutter close (read for moving tris only) */
    __global const float* normals;     /* 3 * n_vertices (zeros where a mesh has none) */
    __global const float* uvs;         /* 2 * n_vertices */
    __global const uint* tri_vidx;     /* 3 * n_tris */
    __global const TriInfo* tri_info;  /* n_tris */
    __global const Sphere* spheres;    /* n_spheres */
    __global const MltBvhNode* nodes;
    __global const uint* prim_index;   /* binary tree: primitive p < n_tris: triangle p, else sphere p - n_tris */
    __global const TriBlock* blocks;   /* wide tree: leaf blocks at shutter open */
    __global const TriBlock* blocks1;  /* wide tree: the same at shutter close (moving blocks only) */
    __global const Material* materials;
    __global const Texture* textures;
    __global const float* texels;
    __global const Light* lights;
    __global const float* light_cdf;   /* n_lights + 1 */
    __global const float* env_data;    /* envmap CDFs and pdfs, see scene/lights.h */
    __global const Camera* cam;
    uint n_tris, n_spheres, n_lights, env_light;
} SceneData;

#define MLT_SCENE_PARAMS \
    __global const float* s_pos0, __global const float* s_pos1, __global const float* s_normals, \
    __global const float* s_uvs, __global const uint* s_tri_vidx, __global const TriInfo* s_tri_info, \
    __global const Sphere* s_spheres, __global const MltBvhNode* s_nodes, __global const uint* s_prim_index, \
    __global const TriBlock* s_blocks, __global const TriBlock* s_blocks1, \
    __global const Material* s_materials, __global const Texture* s_textures, __global const float* s_texels, \
    __global const Light* s_lights, __global const float* s_light_cdf, __global const float* s_env_data, \
    __global const Camera* s_cam, uint s_n_tris, uint s_n_spheres, uint s_n_lights, uint s_env_light

#define MLT_SCENE_INIT(sc) do { \
    (sc).pos0 = s_pos0; (sc).pos1 = s_pos1; (sc).normals = s_normals; (sc).uvs = s_uvs; \
    (sc).tri_vidx = s_tri_vidx; (sc).tri_info = s_tri_info; (sc).spheres = s_spheres; \
    (sc).nodes = s_nodes; (sc).prim_index = s_prim_index; \
    (sc).blocks = s_blocks; (sc).blocks1 = s_blocks1; (sc).materials = s_materials; \
    (sc).textures = s_textures; (sc).texels = s_texels; (sc).lights = s_lights; \
    (sc).light_cdf = s_light_cdf; (sc).env_data = s_env_data; (sc).cam = s_cam; \
    (sc).n_tris = s_n_tris; (sc).n_spheres = s_n_spheres; (sc).n_lights = s_n_lights; \
    (sc).env_light = s_env_light; } while (0)

#endif
