/* textfile: text outputs written atomically (a tmp file beside the output, renamed over it once
 * complete), so that a reader never sees half a file and an error leaves the old one. */
#ifndef SPATE_TEXTFILE_H
#define SPATE_TEXTFILE_H

#include <stddef.h>
#include <stdio.h>

/* Opens PATH.tmp for writing, its name into tmp (cap bytes): the stream, or NULL after
 * log_error ("TMP: cannot write: REASON"). */
FILE *txt_open(const char *path, char *tmp, size_t cap);

/* Closes f and renames tmp over path: 0, or -1 after log_error ("PATH: cannot write: REASON")
 * with tmp removed. */
int txt_commit(FILE *f, const char *tmp, const char *path);

#endif
