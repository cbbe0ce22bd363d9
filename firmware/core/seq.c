/* placeholder while the core is written */
#include "seq.h"
