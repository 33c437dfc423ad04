#pragma once
#define PROBE_ZERO 0.0f
