// The C interface in float: keepout.h under KEEPOUT_REAL_FLOAT, whose names
// carry the _f32 suffix (c_api_body.hpp, docs/c_api.md "Double and float").
#define KEEPOUT_REAL_FLOAT
#include "keepout/keepout.h"

#include "c_api_body.hpp"
