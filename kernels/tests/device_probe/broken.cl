#include "tests/device_probe/broken.h"

__kernel void k(__global float* a) { a[0] = broken_fn(1.0f); }
