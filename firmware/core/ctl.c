/* placeholder while the core is written */
#include "ctl.h"
