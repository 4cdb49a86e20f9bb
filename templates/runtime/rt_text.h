/* rt_text.h - small text helpers for one-line log messages (no locale, no allocation). */
#ifndef RT_TEXT_H
#define RT_TEXT_H

#include <stddef.h>

/* c in lower case if it is an ASCII capital letter, else c. */
int rt_lower(char c);

/* text (NULL: "(null)") made fit for a one-line message, into out[size] (size >= 4): printable
 * ASCII as is, every other byte (control characters such as LF or ESC, DEL, bytes >= 0x80) as
 * \xNN.  If that is longer than size - 1 bytes, the end is kept with "..." before it (keep_tail,
 * for a path) or the start with "..." after it.  Returns out. */
const char *rt_printable(char *out, size_t size, const char *text, int keep_tail);

#endif /* RT_TEXT_H */
