/* Portability macros: the only place with compiler/vendor knowledge. OpenCL C 1.2. */
#ifndef MLT_PORTABLE_H
#define MLT_PORTABLE_H

#define MLT_INLINE inline
/* A hot function with one call site per caller (the BVH leaf test): always inlined, so that
 * PoCL's compiler specialises it in its caller instead of passing the ray and hit through
 * memory. Not for functions called from many places: forcing every MLT_INLINE function
 * inline made path.cl's cold build ~15x slower. */
#ifndef MLT_OPENCL_BUILTINS
#define MLT_HOT_INLINE inline __attribute__((always_inline))
#else   /* Oclgrind (see below): always_inline leaves llvm.experimental.noalias.scope.decl calls it cannot run */
#define MLT_HOT_INLINE inline
#endif
/* The surface and light sampling of a path vertex (surface_at, light_sample): always inlined
 * in programs that define MLT_INLINE_SHADING before this file (the path tracer's and
 * PSSMLT's, one call site each), left to the compiler elsewhere (BDPT calls them from
 * several places, and inlining them all lengthened its cold build). */
#ifdef MLT_INLINE_SHADING
#define MLT_SHADING_INLINE MLT_HOT_INLINE
#else
#define MLT_SHADING_INLINE MLT_INLINE
#endif
/* On every entry point (__kernel MLT_KERNEL_HINT void name(...)): OpenCL C 1.2's
 * vec_type_hint, saying the kernel computes in float4 (its float3 math). Intel's CPU runtime
 * then does not vectorize across work-items: its 8-wide (AVX2) work-item vectorization of
 * these kernels returns wrong values (2026.2: path_li's float3 result shifted by one float
 * from lane to lane, garbage in the gaps; right at work-group sizes <= 4), see
 * bench/bench_runtimes.py. PoCL and GPU compilers take it as a hint only. */
#define MLT_KERNEL_HINT __attribute__((vec_type_hint(float4)))
#define MLT_PI 3.14159265358979323846f
#define MLT_INV_PI 0.31830988618379067154f
#define MLT_INV_2PI 0.15915494309189533577f
#define MLT_INV_4PI 0.07957747154594766788f
/* Clang (PoCL, most GPU drivers) has inline builtins for scalar sqrt, fabs, fmax, fmin,
 * copysign and isfinite: the same IEEE operations as OpenCL's builtins, which PoCL 3.0 calls
 * out of line (~9% of a BDPT sample in perf, and the xmm spills around each call). math.h's
 * mlt_sqrt and the others use them where the compiler has them, else OpenCL's. The host
 * defines MLT_OPENCL_BUILTINS for a device whose back end cannot call the LLVM intrinsics
 * they lower to (llvm.sqrt.f32, ...: Oclgrind; mltcl/device/program.py
 * needs_opencl_builtins), which then gets OpenCL's. */
#if defined(__has_builtin) && !defined(MLT_OPENCL_BUILTINS)
#if __has_builtin(__builtin_sqrtf) && __has_builtin(__builtin_fabsf) && __has_builtin(__builtin_fmaxf) \
    && __has_builtin(__builtin_fminf) && __has_builtin(__builtin_copysignf) && __has_builtin(__builtin_isfinite)
#define MLT_SCALAR_BUILTINS 1
#endif
#endif
/* An int16 lane mask (lanes 0 or -1) as 16 bits, bit l = lane l: AVX-512DQ's vpmovd2m where
 * the compiler has it (PoCL on AVX-512 CPUs), else left undefined (geometry/bvh_packet.h then
 * or-reduces the lanes, ~8 instructions more). */
#if defined(__AVX512DQ__) && defined(__has_builtin)
#if __has_builtin(__builtin_ia32_cvtd2mask512)
#define MLT_MASK16_BITS(m) ((uint)__builtin_ia32_cvtd2mask512(m))
#endif
#endif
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
