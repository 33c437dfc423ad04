/* The packed scene as seen by kernels: SceneData, a private struct of pointers into global
 * buffers. Kernels take MLT_SCENE_PARAMS (inside their MLT_KARGS_<name>) and fill a
 * SceneData with MLT_SCENE_INIT(sc). Struct and macros are generated into
 * geometry/scene_params.h from the SCENE declaration in mltcl/device/kernel_args.py, which
 * PackedScene.upload (mltcl/compile.py) binds by name. */
#ifndef MLT_SCENE_DATA_H
#define MLT_SCENE_DATA_H

/* flag bits MLT_TRI_*, MLT_PRIM_MOVING, MLT_SPHERE_FLIP: common/constants.h */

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

#include "geometry/scene_params.h"

#endif
