/* rt_table.h - a bounded reader of the two-column CSV force table (time [s], force [N]).
 *
 * The rules are those of modelgen.spec.force_table, checked in the same order: the file as a
 * whole first (readable, at most RT_TABLE_MAX_FILE_BYTES bytes), then line by line: LF or CR LF
 * line endings, a UTF-8 byte order mark skipped, at most RT_TABLE_LINE_MAX characters a line and
 * no NUL byte, blank lines skipped, an optional header line (a first line whose time field is
 * not a number), two comma-separated fields, decimal numbers only (whatever LC_NUMERIC the host
 * set), finite values, times strictly increasing, 2 <= points <= capacity.  Nothing is
 * allocated; at most RT_TABLE_MAX_FILE_BYTES + 1 bytes are read, whatever the file (also
 * /dev/zero or a pipe). */
#ifndef RT_TABLE_H
#define RT_TABLE_H

#include <stddef.h>

#define RT_TABLE_LINE_MAX 512             /* characters of a line, without its line ending */
#define RT_TABLE_MAX_FILE_BYTES 16000000LL /* bytes of a table file */
#define RT_TABLE_ERROR_SIZE 320            /* what is wrong with a table, without its path */

/* Read the table at path into times[], forces[] (capacity points each); *points = how many.
 * Returns 0, or 1 with the first problem in error[RT_TABLE_ERROR_SIZE] as
 * "<where>: expected <what>, got <what>" (where: "<file>", "<table>", "line N" or "line N, time"). */
int rt_table_read(const char *path, double *times, double *forces, int capacity, int *points, char *error);

#endif /* RT_TABLE_H */
