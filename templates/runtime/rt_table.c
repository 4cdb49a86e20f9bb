/* rt_table.c - see rt_table.h. */
#include "rt_table.h"

#include <errno.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rt_text.h"

static int is_digit(char c) { return c >= '0' && c <= '9'; }

/* 1 if text (already trimmed) is a decimal number [+-] digits [. digits] [e [+-] digits] (or .digits). */
static int is_decimal(const char *p) {
    int digits = 0;
    if (*p == '+' || *p == '-') p++;
    for (; is_digit(*p); p++) digits++;
    if (*p == '.') {
        for (p++; is_digit(*p); p++) digits++;
    }
    if (digits == 0) return 0;
    if (*p == 'e' || *p == 'E') {
        int exponent = 0;
        p++;
        if (*p == '+' || *p == '-') p++;
        for (; is_digit(*p); p++) exponent++;
        if (exponent == 0) return 0;
    }
    return *p == '\0';
}

/* 1 if text is [+-] nan, inf or infinity (any case): a number, but not a finite one. */
static int is_nonfinite_word(const char *p) {
    static const char *const words[] = {"nan", "inf", "infinity"};
    size_t w, k;
    if (*p == '+' || *p == '-') p++;
    for (w = 0; w < sizeof words / sizeof words[0]; w++) {
        for (k = 0; words[w][k] != '\0' && rt_lower(p[k]) == words[w][k]; k++) {
        }
        if (words[w][k] == '\0' && p[k] == '\0') return 1;
    }
    return 0;
}

/* The value of a decimal number (is_decimal) whatever LC_NUMERIC the host set: strtod expects the
 * locale's decimal point, so '.' is replaced by it.  1 with *value set if strtod took the whole
 * text, else 0 (a host whose strtod and localeconv disagree). */
static int decimal_value(const char *text, double *value) {
    char buffer[2 * RT_TABLE_LINE_MAX + 16], *end;
    const char *point = localeconv()->decimal_point;
    size_t n = 0, m = (point != NULL && point[0] != '\0') ? strlen(point) : 0;
    for (; *text != '\0'; text++) {
        if (n + m + 1 >= sizeof buffer) return 0; /* not for a field of a line (one point): a huge decimal point */
        if (*text == '.' && m > 0) {
            memcpy(buffer + n, point, m);
            n += m;
        } else {
            buffer[n++] = *text;
        }
    }
    buffer[n] = '\0';
    *value = strtod(buffer, &end);
    return end == buffer + n;
}

static char *trim(char *p) {
    char *end;
    while (*p == ' ' || *p == '\t') p++;
    end = p + strlen(p);
    while (end > p && (end[-1] == ' ' || end[-1] == '\t')) *--end = '\0';
    return p;
}

/* One line (without its line ending, no NUL byte): appends a point, or returns 1 with the reason. */
static int table_line(long long line, char *text, double *times, double *forces, int capacity, int *n,
                      int *header_allowed, char *error) {
    static const char *const columns[] = {"time", "force"};
    static const char *const meaning[] = {"a time in s", "a force in N"};
    char *field[2], *comma, excerpt[48];
    double value[2];
    int k, count = 1;
    const char *p;
    for (p = text; *p == ' ' || *p == '\t'; p++) {
    }
    if (*p == '\0') return 0; /* blank line */
    for (p = text; *p != '\0'; p++) count += *p == ',';
    if (count != 2) {
        snprintf(error, RT_TABLE_ERROR_SIZE,
                 "line %lld: expected 2 comma-separated columns (time in s, force in N), got %d", line, count);
        return 1;
    }
    comma = strchr(text, ',');
    *comma = '\0';
    field[0] = trim(text);
    field[1] = trim(comma + 1);
    if (*header_allowed) {
        *header_allowed = 0;
        if (!is_decimal(field[0]) && !is_nonfinite_word(field[0])) return 0; /* the header line */
    }
    for (k = 0; k < 2; k++) {
        if (!is_decimal(field[k])) {
            snprintf(error, RT_TABLE_ERROR_SIZE, "line %lld, %s: expected a finite decimal number (%s), got '%s'",
                     line, columns[k], meaning[k], rt_printable(excerpt, sizeof excerpt, field[k], 0));
            return 1;
        }
        if (!decimal_value(field[k], &value[k])) {
            snprintf(error, RT_TABLE_ERROR_SIZE,
                     "line %lld, %s: expected a decimal number (%s) the C library reads in the host's locale, "
                     "got '%s'", line, columns[k], meaning[k], rt_printable(excerpt, sizeof excerpt, field[k], 0));
            return 1;
        }
        if (!isfinite(value[k])) {
            snprintf(error, RT_TABLE_ERROR_SIZE, "line %lld, %s: expected a finite decimal number (%s), got '%s'",
                     line, columns[k], meaning[k], rt_printable(excerpt, sizeof excerpt, field[k], 0));
            return 1;
        }
    }
    if (*n > 0 && !(value[0] > times[*n - 1])) {
        snprintf(error, RT_TABLE_ERROR_SIZE,
                 "line %lld, time: expected a time greater than the previous one, %.17g s (times strictly "
                 "increasing), got %.17g", line, times[*n - 1], value[0]);
        return 1;
    }
    if (*n == capacity) {
        snprintf(error, RT_TABLE_ERROR_SIZE,
                 "line %lld: expected at most %d points (the capacity fixed at generation, max_points), got more",
                 line, capacity);
        return 1;
    }
    times[*n] = value[0];
    forces[*n] = value[1];
    (*n)++;
    return 0;
}

int rt_table_read(const char *path, double *times, double *forces, int capacity, int *points, char *error) {
    char text[RT_TABLE_LINE_MAX + 5]; /* byte order mark, RT_TABLE_LINE_MAX characters, CR, NUL */
    FILE *file;
    long long line = 0, bytes = 0;
    int n = 0, header_allowed = 1, c = 0;
    *points = 0;
    error[0] = '\0';
    file = fopen(path, "rb");
    if (file == NULL) {
        snprintf(error, RT_TABLE_ERROR_SIZE, "<file>: expected a readable CSV file, got %s", strerror(errno));
        return 1;
    }
    while (c != EOF) {
        size_t len = 0; /* characters of the line; the first sizeof text - 1 of them in text[] */
        int nul = 0, last = 0;
        line++;
        while ((c = getc(file)) != EOF && ++bytes <= RT_TABLE_MAX_FILE_BYTES && c != '\n') {
            if (len < sizeof text - 1) text[len] = (char)c;
            len++;
            nul |= c == '\0';
            last = c;
        }
        if (c == EOF && ferror(file)) { /* e.g. a directory */
            snprintf(error, RT_TABLE_ERROR_SIZE, "<file>: expected a readable CSV file, got %s", strerror(errno));
            break;
        }
        if (bytes > RT_TABLE_MAX_FILE_BYTES) {
            snprintf(error, RT_TABLE_ERROR_SIZE, "<file>: expected at most %lld bytes, got more",
                     RT_TABLE_MAX_FILE_BYTES);
            break;
        }
        if (error[0] != '\0') continue; /* an error was found: only the size of the rest still matters */
        if (line == 1 && len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
            (unsigned char)text[2] == 0xBF) { /* UTF-8 byte order mark: not part of the line */
            memmove(text, text + 3, (len < sizeof text - 1 ? len : sizeof text - 1) - 3);
            len -= 3;
        }
        if (len > 0 && last == '\r') len--;
        if (nul) {
            snprintf(error, RT_TABLE_ERROR_SIZE, "line %lld: expected text without NUL bytes, got a NUL byte", line);
        } else if (len > RT_TABLE_LINE_MAX) {
            snprintf(error, RT_TABLE_ERROR_SIZE, "line %lld: expected at most %d characters, got %llu", line,
                     RT_TABLE_LINE_MAX, (unsigned long long)len);
        } else {
            text[len] = '\0';
            table_line(line, text, times, forces, capacity, &n, &header_allowed, error);
        }
    }
    fclose(file);
    if (error[0] == '\0' && n < 2)
        snprintf(error, RT_TABLE_ERROR_SIZE, "<table>: expected at least 2 points (time, force), got %d", n);
    if (error[0] != '\0') return 1;
    *points = n;
    return 0;
}
