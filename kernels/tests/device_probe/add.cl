#include "tests/device_probe/util.h"
#include "tests/device_probe/util.h"

__kernel void add(__global const float* a, __global const float* b,
                  __global float* out, const int n)
{
    int gid = get_global_id(0);
    if (gid >= n) return;
    out[gid] = probe_add(a[gid], b[gid]) * SCALE;
}
