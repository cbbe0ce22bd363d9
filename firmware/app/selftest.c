/* placeholder */
#include "selftest.h"
