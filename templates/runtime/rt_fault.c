/* rt_fault.c - see rt_fault.h. */
#include "rt_fault.h"

#include <stddef.h>

int rt_fail_bound(rt_fault *fault, const char *what, const char *name, int index, rt_real value,
                  const char *bound_name, rt_real bound) {
    if (fault != NULL) {
        fault->what = what;
        fault->name = name;
        fault->index = index;
        fault->value = value;
        fault->bound_name = bound_name;
        fault->bound = bound;
    }
    return 1;
}

int rt_fail(rt_fault *fault, const char *what, const char *name, int index, rt_real value) {
    return rt_fail_bound(fault, what, name, index, value, NULL, RT(0.0));
}
