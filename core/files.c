/* Atomic output: every file is written under a temporary name and renamed when complete, so a
 * crash or an error never leaves a half-written file under the name a user or a farm trusts. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int mb_temp_path(const char *final_path, char *buf, size_t buf_size)
{
    const char *slash = strrchr(final_path, '/');
    int dir_len = slash ? (int)(slash - final_path + 1) : 0;
    const char *name = slash ? slash + 1 : final_path;
    int n = snprintf(buf, buf_size, "%.*s.%s.tmp-%ld", dir_len, final_path, name, (long)getpid());
    return n > 0 && (size_t)n < buf_size;
}

mb_result mb_commit_file(const char *tmp_path, const char *final_path, mb_error *err)
{
    if (rename(tmp_path, final_path) != 0) {
        int e = errno;
        remove(tmp_path);
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write: %s", final_path, strerror(e));
    }
    return MB_OK;
}
