#include "textfile.h"

#include <errno.h>
#include <string.h>

#include "log.h"

FILE *txt_open(const char *path, char *tmp, size_t cap) {
    snprintf(tmp, cap, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) log_error("%s: cannot write: %s", tmp, strerror(errno));
    return f;
}

int txt_commit(FILE *f, const char *tmp, const char *path) {
    if (fclose(f) || rename(tmp, path)) {
        log_error("%s: cannot write: %s", path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}
