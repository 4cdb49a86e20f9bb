/* rt_fault.h - what went wrong in a model function, without formatting a message.
 *
 * The model cores (templates/models) use nothing from the C library but math.h, so a fault is
 * a static text and the number it concerns; whoever calls the core (the FMU layer, an
 * application) turns it into a message, e.g. "Lambda must be positive (Lambda = -1)". */
#ifndef RT_FAULT_H
#define RT_FAULT_H

#include "rt_real.h"

typedef struct {
    const char *what; /* what is wrong, e.g. "Lambda must be positive" */
    const char *name; /* the quantity shown with it, e.g. "Lambda" or "t" */
    int index;        /* 1-based element of name (shown as name[index]), 0 for a scalar */
    rt_real value;    /* its value */
    const char *bound_name; /* NULL, or the limit it was held against, e.g. "minimum delay" */
    rt_real bound;          /* the value of that limit */
} rt_fault;

/* Fill *fault (if not NULL) and return 1: `return rt_fail(fault, "KD must be positive", "KD", 2, p->KD[1]);` */
int rt_fail(rt_fault *fault, const char *what, const char *name, int index, rt_real value);

/* The same with the limit the value was held against: rt_fail_bound(fault, "...", "step", 0, h, "minimum delay", d). */
int rt_fail_bound(rt_fault *fault, const char *what, const char *name, int index, rt_real value,
                  const char *bound_name, rt_real bound);

#endif /* RT_FAULT_H */
