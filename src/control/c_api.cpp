// The C interface in double: keepout.h's names as declared (c_api_body.hpp).
#include "keepout/keepout.h"

#include "c_api_body.hpp"
