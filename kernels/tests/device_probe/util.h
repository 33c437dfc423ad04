#ifndef DEVICE_PROBE_UTIL_H
#define DEVICE_PROBE_UTIL_H
#include "tests/device_probe/inner.h"
inline float probe_add(float x, float y) { return x + y + PROBE_ZERO; }
#endif
