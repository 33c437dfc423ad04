/* Test wrappers for the camera as a sensor (kernels/scene/camera.h): importance and
 * direction density for given rays, and film position -> camera_ray -> film position. */
#include "common/portable.h"
#include "common/types.h"
#include "common/math.h"
#include "common/sampling.h"
#include "geometry/ray.h"
#include "scene/camera.h"

/* data: o (3), d (3) per ray -> out: We, pdf_dir_w, film x, film y (NaN off the film) */
__kernel void camera_test_we(MLT_KARGS_camera_test_we)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    float3 o = vload3(2u * gid, data), d = vload3(2u * gid + 1u, data);
    float2 film = (float2)(NAN, NAN);
    float we = camera_we(cam, o, d, &film);
    if (!(we > 0.0f)) film = (float2)(NAN, NAN);
    vstore4((float4)(we, camera_pdf_dir_w(cam, o, d), film.x, film.y), gid, out);
}

/* data: film (2), lens u (2) per sample -> out: ray o (3), d (3), film position back (2) */
__kernel void camera_test_roundtrip(MLT_KARGS_camera_test_roundtrip)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    float4 q = vload4(gid, data);
    Ray r = camera_ray(cam, q.xy, q.zw, 0.0f);
    float2 back = (float2)(NAN, NAN);
    if (!camera_film_pos(cam, r.o, r.d, &back)) back = (float2)(NAN, NAN);
    __global float* w = out + 8u * gid;
    w[0] = r.o.x; w[1] = r.o.y; w[2] = r.o.z; w[3] = r.d.x; w[4] = r.d.y; w[5] = r.d.z;
    w[6] = back.x; w[7] = back.y;
}

/* data: points p (3), lens u (2) per sample -> out: p_lens (3), wi (3), dist, pdf_w, we, film (2), ok */
__kernel void camera_test_sample_wi(MLT_KARGS_camera_test_sample_wi)
{
    uint gid = get_global_id(0);
    if (gid >= n) return;
    __global const float* q = data + 5u * gid;
    CameraSample cs;
    int ok = camera_sample_wi(cam, (float3)(q[0], q[1], q[2]), (float2)(q[3], q[4]), &cs);
    __global float* w = out + 12u * gid;
    w[0] = cs.p_lens.x; w[1] = cs.p_lens.y; w[2] = cs.p_lens.z; w[3] = cs.wi.x; w[4] = cs.wi.y; w[5] = cs.wi.z;
    w[6] = cs.dist; w[7] = cs.pdf_w; w[8] = cs.we; w[9] = cs.film.x; w[10] = cs.film.y; w[11] = ok ? 1.0f : 0.0f;
}
