/* placeholder while the core is written */
#include "servo.h"
