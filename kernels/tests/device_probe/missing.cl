// line 1
#include "tests/device_probe/does_not_exist.h"
