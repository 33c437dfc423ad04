/* Portability macros: the only place with compiler/vendor knowledge. OpenCL C 1.2. */
#ifndef MLT_PORTABLE_H
#define MLT_PORTABLE_H

#define MLT_INLINE inline
#define MLT_PI 3.14159265358979323846f
#define MLT_INV_PI 0.31830988618379067154f
#define MLT_INV_2PI 0.15915494309189533577f
#define MLT_INV_4PI 0.07957747154594766788f
#define MLT_EPS_RAY 1e-5f
#define MLT_INF 1e30f

/* host/kernel constants (NULL_INDEX, enum codes, ...), generated from mltcl/device/constants.py */
#include "common/constants.h"
/* kernel parameter lists MLT_KARGS_<kernel>, generated from mltcl/device/kernel_args.py */
#include "common/kernel_args.h"

#ifndef MLT_BVH_STACK
#define MLT_BVH_STACK 64
#endif

#endif
