/* rt_text.c - see rt_text.h. */
#include "rt_text.h"

#include <string.h>

int rt_lower(char c) { return c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c; }

/* Bytes of c in the output of rt_printable: 1 (printable ASCII) or 4 (\xNN). */
static size_t printable_width(char c) { return c >= 0x20 && c < 0x7F ? 1 : 4; }

static size_t put_printable(char *out, size_t n, char c) {
    static const char hex[] = "0123456789abcdef";
    const unsigned int byte = (unsigned char)c;
    if (printable_width(c) == 1) {
        out[n++] = c;
    } else {
        out[n++] = '\\';
        out[n++] = 'x';
        out[n++] = hex[byte >> 4];
        out[n++] = hex[byte & 0xFu];
    }
    return n;
}

const char *rt_printable(char *out, size_t size, const char *text, int keep_tail) {
    size_t length, width = 0, room, k, start = 0, end, n = 0;
    if (size < 4) {
        if (size > 0) out[0] = '\0';
        return out;
    }
    if (text == NULL) text = "(null)";
    length = strlen(text);
    for (k = 0; k < length; k++) width += printable_width(text[k]);
    room = size - 1;
    end = length;
    if (width > room) { /* keep what fits next to "..." */
        width = 0;
        if (keep_tail) {
            for (start = length; start > 0 && width + printable_width(text[start - 1]) <= room - 3; start--)
                width += printable_width(text[start - 1]);
            memcpy(out, "...", 3);
            n = 3;
        } else {
            for (end = 0; end < length && width + printable_width(text[end]) <= room - 3; end++)
                width += printable_width(text[end]);
        }
    }
    for (k = start; k < end; k++) n = put_printable(out, n, text[k]);
    if (end < length) {
        memcpy(out + n, "...", 3);
        n += 3;
    }
    out[n] = '\0';
    return out;
}
