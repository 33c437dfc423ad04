/* PSSMLT (Kelemen et al. 2002) over the path tracer: the engine's target is path_sample()
 * reading the fixed primary-sample layout of integrators/pss.h; u[0..1] cover the film. */
#define MLT_INLINE_SHADING 1      /* common/portable.h */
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
#include "scene/texture.h"
#include "scene/bsdf.h"
#include "integrators/pss.h"
#include "integrators/manifold.h"
#include "integrators/path.h"

#define MLT_TARGET_PARAMS MLT_PSSMLT_TARGET_PARAMS   /* scene, max_depth, rr_depth */
#define MLT_TARGET_SETUP SceneData sc; MLT_SCENE_INIT(sc); \
    float2 film_scale = (float2)((float)sc.cam->width, (float)sc.cam->height);
#define MLT_TARGET_EVAL(ps, film, tag) \
    path_sample(&sc, (ps), (float2)(0.0f, 0.0f), film_scale, max_depth, rr_depth, (film))

#include "mlt/primary_sample.h"
