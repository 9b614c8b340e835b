/* Atomic, exclusive output: every file is written under a fresh temporary name and renamed when
 * complete, so a crash or an error never leaves a half-written file under the name a user or a
 * farm trusts. The temporary is created with O_CREAT|O_EXCL|O_NOFOLLOW under a random name, so
 * a file or symbolic link planted where it would go is never followed, truncated or written. */
#define _GNU_SOURCE /* O_NOFOLLOW, O_CLOEXEC, getrandom */
#include "core/files.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* Six random name characters (a-z0-9); getrandom, else the clock and the address of the buffer
 * (a collision only costs another try). */
static void random_suffix(char out[7], unsigned attempt)
{
    static const char digits[] = "abcdefghijklmnopqrstuvwxyz0123456789";
    unsigned char bytes[6];
    if (getrandom(bytes, sizeof bytes, GRND_NONBLOCK) != (ssize_t)sizeof bytes) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        unsigned long long v = (unsigned long long)ts.tv_nsec * 2654435761ull ^ (unsigned long long)(size_t)out ^
                               (unsigned long long)attempt * 40503u;
        for (int i = 0; i < 6; ++i, v >>= 8)
            bytes[i] = (unsigned char)v;
    }
    for (int i = 0; i < 6; ++i)
        out[i] = digits[bytes[i] % 36];
    out[6] = 0;
}

int mb_temp_create(const char *final_path, char *tmp, size_t tmp_size, mb_error *err)
{
    const char *slash = strrchr(final_path, '/');
    const int dir_len = slash ? (int)(slash - final_path + 1) : 0;
    const char *name = slash ? slash + 1 : final_path;
    for (unsigned attempt = 0; attempt < 100; ++attempt) {
        char suffix[7];
        random_suffix(suffix, attempt);
        int n = snprintf(tmp, tmp_size, "%.*s.%s.tmp-%ld-%s", dir_len, final_path, name, (long)getpid(), suffix);
        if (n < 0 || (size_t)n >= tmp_size) {
            if (tmp_size)
                tmp[0] = 0;
            mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", final_path);
            return -1;
        }
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd >= 0)
            return fd;
        if (errno != EEXIST) {
            int e = errno;
            tmp[0] = 0;
            mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create: %s", final_path, strerror(e));
            return -1;
        }
    }
    tmp[0] = 0;
    mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create a temporary file beside it (every name taken)", final_path);
    return -1;
}

FILE *mb_temp_fopen(const char *final_path, char *tmp, size_t tmp_size, mb_error *err)
{
    int fd = mb_temp_create(final_path, tmp, tmp_size, err);
    if (fd < 0)
        return NULL;
    FILE *f = fdopen(fd, "w");
    if (!f) {
        int e = errno;
        close(fd);
        unlink(tmp);
        tmp[0] = 0;
        mb_error_set(err, MB_ERR_NOMEM, "%s: cannot open: %s", final_path, strerror(e));
    }
    return f;
}

int mb_file_create_new(const char *path, mb_error *err)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) {
        int e = errno;
        mb_error_set(err, MB_ERR_OUTPUT,
                     e == EEXIST ? "%s: exists (a file or a link maskbake did not make); not replaced"
                                 : "%s: cannot create: %s",
                     path, strerror(e));
    }
    return fd;
}

mb_result mb_private_dir_create(const char *near_path, char *dir, size_t dir_size, mb_error *err)
{
    const char *slash = strrchr(near_path, '/');
    const int dir_len = slash ? (int)(slash - near_path + 1) : 0;
    /* The pid in the name lets a batch that stops this process find and remove the folder. */
    int n = snprintf(dir, dir_size, "%.*s.maskbake-%ld-XXXXXX", dir_len, near_path, (long)getpid());
    if (n < 0 || (size_t)n >= dir_size) {
        if (dir_size)
            dir[0] = 0;
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", near_path);
    }
    if (!mkdtemp(dir)) { /* mode 0700: no one else can plant a file inside */
        int e = errno;
        dir[0] = 0;
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create a private folder beside it: %s", near_path,
                            strerror(e));
    }
    return MB_OK;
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

mb_result mb_file_write_atomic(const char *path, mb_result (*write)(FILE *f, void *user, mb_error *err),
                               void *user, mb_error *err)
{
    char tmp[PATH_MAX + 32];
    FILE *f = mb_temp_fopen(path, tmp, sizeof tmp, err);
    if (!f)
        return MB_ERR_OUTPUT;
    errno = 0;
    mb_result r = write(f, user, err);
    int e = ferror(f) ? (errno ? errno : EIO) : 0;
    if (fclose(f) != 0 && !e)
        e = errno ? errno : EIO;
    if (r == MB_OK && e)
        r = mb_error_set(err, MB_ERR_OUTPUT, "%s: write failed: %s", path, strerror(e));
    if (r != MB_OK) {
        remove(tmp);
        return r;
    }
    return mb_commit_file(tmp, path, err);
}
