/* set.c - output sets and the folder's record of what maskbake owns (maskbake/output.h): staging,
 * the journal that is the commit point, and the roll-forward every commit and reader runs first. */
#define _GNU_SOURCE /* O_NOFOLLOW, O_DIRECTORY, O_CLOEXEC, flock */
#include "maskbake/output.h"
#include "core/files.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#define RECORD_HEADER "maskbake owned 1\n"
#define JOURNAL_HEADER "maskbake commit 1\n"
#define GROUP_MAX 64

/* ---------------------------------------------------------------- the record */

typedef struct owned_file {
    char group[GROUP_MAX];
    uint64_t hash, size;
    char *name;
} owned_file;

typedef struct record {
    owned_file *files;
    size_t count, cap;
    int out_of_memory;
} record;

static void record_free(record *r)
{
    for (size_t i = 0; i < r->count; ++i)
        free(r->files[i].name);
    free(r->files);
    memset(r, 0, sizeof *r);
}

static void record_add(record *r, const char *group, uint64_t hash, uint64_t size, const char *name)
{
    if (r->out_of_memory)
        return;
    if (r->count == r->cap) {
        size_t cap = r->cap ? 2 * r->cap : 16;
        owned_file *grown = realloc(r->files, cap * sizeof *grown);
        if (!grown) {
            r->out_of_memory = 1;
            return;
        }
        r->files = grown;
        r->cap = cap;
    }
    owned_file *f = &r->files[r->count];
    snprintf(f->group, sizeof f->group, "%s", group);
    f->hash = hash;
    f->size = size;
    if (!(f->name = strdup(name))) {
        r->out_of_memory = 1;
        return;
    }
    ++r->count;
}

static const owned_file *record_find(const record *r, const char *name)
{
    for (size_t i = 0; i < r->count; ++i)
        if (!strcmp(r->files[i].name, name))
            return &r->files[i];
    return NULL;
}

/* A plain file name of the folder: no '/', no newline, not "." or "..", not ours. */
static int plain_name(const char *name)
{
    return name[0] && !strchr(name, '/') && !strchr(name, '\n') && strcmp(name, ".") && strcmp(name, "..") &&
           strcmp(name, MB_OUTPUT_RECORD) && strcmp(name, MB_OUTPUT_JOURNAL);
}

static int plain_group(const char *g)
{
    size_t n = strlen(g);
    if (!n || n >= GROUP_MAX)
        return 0;
    for (const char *p = g; *p; ++p)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') || *p == '.' ||
              *p == '_' || *p == '-'))
            return 0;
    return 1;
}

/* Parses "GROUP HASH SIZE NAME" (the rest of the line is the name); 0 when malformed. */
static int parse_owned(const char *line, record *r)
{
    char group[GROUP_MAX];
    unsigned long long hash, size;
    int used = 0;
    if (sscanf(line, "%63s %16llx %llu %n", group, &hash, &size, &used) != 3 || !used || !plain_group(group) ||
        !plain_name(line + used))
        return 0;
    record_add(r, group, hash, size, line + used);
    return 1;
}

/* Reads the whole of dir/name (at most 64 MiB, a regular file, no link followed) into a new
 * NUL-terminated buffer; NULL with *missing set when there is none. */
static char *read_text(int dirfd, const char *name, int *missing)
{
    *missing = 0;
    int fd = openat(dirfd, name, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) {
        *missing = errno == ENOENT;
        return NULL;
    }
    struct stat st;
    char *text = NULL;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size < (64 << 20) &&
        (text = malloc((size_t)st.st_size + 1))) {
        size_t got = 0;
        ssize_t n;
        while (got < (size_t)st.st_size && (n = read(fd, text + got, (size_t)st.st_size - got)) > 0)
            got += (size_t)n;
        text[got] = 0;
    }
    close(fd);
    return text;
}

/* The record of the folder dirfd; an unreadable or malformed record owns nothing. */
static void record_read(int dirfd, record *r)
{
    memset(r, 0, sizeof *r);
    int missing;
    char *text = read_text(dirfd, MB_OUTPUT_RECORD, &missing);
    if (!text || strncmp(text, RECORD_HEADER, strlen(RECORD_HEADER))) {
        free(text);
        return;
    }
    for (char *line = text + strlen(RECORD_HEADER), *nl; *line; line = nl + 1) {
        if (!(nl = strchr(line, '\n')))
            break; /* a line without its end was never written whole */
        *nl = 0;
        if (!parse_owned(line, r)) {
            record_free(r);
            break;
        }
    }
    free(text);
}

/* ---------------------------------------------------------------- text buffers */

typedef struct text {
    char *s;
    size_t len, cap;
    int out_of_memory;
} text;

static void text_add(text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Appends printf-formatted text (a failed allocation is remembered in out_of_memory). */
static void text_add(text *t, const char *fmt, ...)
{
    if (t->out_of_memory)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(t->s ? t->s + t->len : NULL, t->s ? t->cap - t->len : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            t->out_of_memory = 1;
            return;
        }
        if (t->s && t->len + (size_t)n < t->cap) {
            t->len += (size_t)n;
            return;
        }
        size_t cap = (t->cap ? 2 * t->cap : 1024) + (size_t)n;
        char *grown = realloc(t->s, cap);
        if (!grown) {
            t->out_of_memory = 1;
            return;
        }
        t->s = grown;
        t->cap = cap;
    }
}

static void text_owned(text *t, const char *prefix, const owned_file *f)
{
    text_add(t, "%s%s %016llx %llu %s\n", prefix, f->group, (unsigned long long)f->hash, (unsigned long long)f->size,
             f->name);
}

/* ---------------------------------------------------------------- files */

static int join(char *buf, size_t size, const char *dir, const char *name)
{
    int n = snprintf(buf, size, "%s/%s", dir, name);
    return n > 0 && (size_t)n < size;
}

static mb_result hash_fd(int fd, const char *path, uint64_t *hash, uint64_t *size, mb_error *err)
{
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: not a regular file", path);
    enum { CHUNK = 1 << 20 };
    char *buf = malloc(CHUNK);
    XXH3_state_t *state = XXH3_createState();
    mb_result r = MB_OK;
    if (!buf || !state) {
        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory hashing it", path);
    } else {
        XXH3_64bits_reset(state);
        uint64_t total = 0;
        ssize_t n;
        while ((n = read(fd, buf, CHUNK)) > 0) {
            XXH3_64bits_update(state, buf, (size_t)n);
            total += (uint64_t)n;
        }
        if (n < 0)
            r = mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot read: %s", path, strerror(errno));
        *hash = XXH3_64bits_digest(state);
        *size = total;
    }
    XXH3_freeState(state);
    free(buf);
    return r;
}

mb_result mb_output_file_hash(const char *path, uint64_t *hash, uint64_t *size, mb_error *err)
{
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot read: %s", path, strerror(errno));
    mb_result r = hash_fd(fd, path, hash, size, err);
    close(fd);
    return r;
}

/* Writes text to dir/name atomically and durably: an exclusive temporary, fsync, rename, fsync
 * of the folder. */
static mb_result write_file_atomic(const char *dir, int dirfd, const char *name, const text *t, mb_error *err)
{
    char path[PATH_MAX], tmp[PATH_MAX + 64];
    if (!join(path, sizeof path, dir, name))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", dir);
    int fd = mb_temp_create(path, tmp, sizeof tmp, err);
    if (fd < 0)
        return MB_ERR_OUTPUT;
    size_t done = 0;
    int e = 0;
    while (done < t->len && !e) {
        ssize_t n = write(fd, t->s + done, t->len - done);
        if (n < 0)
            e = errno == EINTR ? 0 : errno;
        else
            done += (size_t)n;
    }
    if (!e && fsync(fd) != 0)
        e = errno;
    if (close(fd) != 0 && !e)
        e = errno;
    if (e) {
        unlink(tmp);
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write: %s", path, strerror(e));
    }
    if (rename(tmp, path) != 0) {
        e = errno;
        unlink(tmp);
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot write: %s", path, strerror(e));
    }
    fsync(dirfd);
    return MB_OK;
}

/* Removes the staging folder dir/name and what is inside it, two levels deep (the staged
 * files, and a writer's own private folder with its files), never following a link. */
static void remove_tree_at(int parent, const char *name, int depth)
{
    int fd = openat(parent, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd >= 0) {
        DIR *d = fdopendir(fd);
        if (!d) {
            close(fd);
        } else {
            struct dirent *e;
            while ((e = readdir(d))) {
                if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                    continue;
                if (unlinkat(dirfd(d), e->d_name, 0) != 0 && errno == EISDIR && depth > 0)
                    remove_tree_at(dirfd(d), e->d_name, depth - 1);
            }
            closedir(d);
        }
    }
    unlinkat(parent, name, AT_REMOVEDIR);
}

/* The pid in a name "<prefix><pid>-..." when that process is gone (on this host), else 0. */
static long dead_pid(const char *digits)
{
    char *end;
    long pid = strtol(digits, &end, 10);
    if (pid <= 0 || *end != '-' || pid == (long)getpid())
        return 0;
    return kill((pid_t)pid, 0) != 0 && errno == ESRCH ? pid : 0;
}

/* Removes what killed runs left in the locked folder dirfd: staging folders
 * (.maskbake-PID-XXXXXX) whose process is gone and whose lock nobody holds, and temporaries
 * (.NAME.tmp-PID-XXXXXX) whose process is gone. A journal's staging folder is not one: the
 * journal is finished before this runs. */
static void sweep_orphans(int dirfd)
{
    int fd = dup(dirfd);
    DIR *d = fd >= 0 ? fdopendir(fd) : NULL;
    if (!d) {
        if (fd >= 0)
            close(fd);
        return;
    }
    lseek(fd, 0, SEEK_SET);
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *tmp = e->d_name[0] == '.' ? strstr(e->d_name, ".tmp-") : NULL;
        if (!strncmp(e->d_name, ".maskbake-", 10) && dead_pid(e->d_name + 10)) {
            int sfd = openat(dirfd, e->d_name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
            if (sfd >= 0 && flock(sfd, LOCK_EX | LOCK_NB) == 0)
                remove_tree_at(dirfd, e->d_name, 2);
            if (sfd >= 0)
                close(sfd);
        } else if (tmp && dead_pid(tmp + 5)) {
            unlinkat(dirfd, e->d_name, 0);
        }
    }
    closedir(d);
}

/* Opens dir and takes its exclusive lock (waiting for another commit to end); -1 when dir
 * cannot be opened (errno set). */
static int lock_dir(const char *dir)
{
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    while (flock(fd, LOCK_EX) != 0)
        if (errno != EINTR) {
            int e = errno;
            close(fd);
            errno = e;
            return -1;
        }
    return fd;
}

/* ---------------------------------------------------------------- the roll-forward */

/* Step 4 of a commit from its journal's text (maskbake/output.h), in the locked folder dirfd: moves,
 * removals, the record, the journal's removal, the staging folder's. Every part may already be
 * done (a commit interrupted part-way, or one that finished but for the journal's removal). */
static mb_result roll_forward(const char *dir, int dirfd, char *journal, mb_error *err)
{
    const size_t head = strlen(JOURNAL_HEADER);
    if (strncmp(journal, JOURNAL_HEADER, head) || !strstr(journal, "\nend\n"))
        return mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: not a maskbake commit journal; remove it", dir,
                            MB_OUTPUT_JOURNAL);
    char staging[NAME_MAX + 1] = "";
    record next = {0};
    text owned = {0};
    mb_result r = MB_OK;
    text_add(&owned, "%s", RECORD_HEADER);
    /* Two passes: the moves and removals in order, then the record. */
    for (int pass = 0; pass < 2 && r == MB_OK; ++pass) {
        char *copy = strdup(journal + head);
        if (!copy) {
            r = mb_error_set(err, MB_ERR_NOMEM, "out of memory");
            break;
        }
        for (char *line = copy, *nl; r == MB_OK && *line && (nl = strchr(line, '\n')); line = nl + 1) {
            *nl = 0;
            if (!strncmp(line, "staging ", 8)) {
                const char *name = line + 8;
                if (strncmp(name, ".maskbake-", 10) || strchr(name, '/') || strlen(name) > NAME_MAX)
                    r = mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: names no staging folder; remove it", dir,
                                     MB_OUTPUT_JOURNAL);
                else
                    snprintf(staging, sizeof staging, "%s", name);
            } else if (!strncmp(line, "move ", 5) && pass == 0) {
                const char *name = line + 5;
                char from[PATH_MAX];
                if (!staging[0] || !plain_name(name) || snprintf(from, sizeof from, "%s/%s", staging, name) >= (int)sizeof from) {
                    r = mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: a malformed move; remove it", dir, MB_OUTPUT_JOURNAL);
                } else if (renameat(dirfd, from, dirfd, name) != 0 && errno != ENOENT) {
                    /* ENOENT: moved already (or lost with its staging folder: then it is absent,
                     * and the record entry below owns nothing that is there) */
                    r = mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: cannot move into place: %s", dir, name,
                                     strerror(errno));
                }
            } else if (!strncmp(line, "remove ", 7) && pass == 0) {
                record stale = {0};
                if (!parse_owned(line + 7, &stale)) {
                    r = mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: a malformed removal; remove it", dir,
                                     MB_OUTPUT_JOURNAL);
                } else {
                    /* removed only while it still holds the bytes recorded for it */
                    const owned_file *f = &stale.files[0];
                    int fd = openat(dirfd, f->name, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
                    uint64_t h = 0, size = 0;
                    if (fd >= 0 && hash_fd(fd, f->name, &h, &size, NULL) == MB_OK && h == f->hash && size == f->size)
                        unlinkat(dirfd, f->name, 0);
                    if (fd >= 0)
                        close(fd);
                }
                record_free(&stale);
            } else if (!strncmp(line, "owned ", 6) && pass == 1) {
                if (!parse_owned(line + 6, &next))
                    r = mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: a malformed record line; remove it", dir,
                                     MB_OUTPUT_JOURNAL);
            }
        }
        free(copy);
        if (pass == 0 && r == MB_OK)
            fsync(dirfd);
    }
    for (size_t i = 0; i < next.count; ++i)
        text_owned(&owned, "", &next.files[i]);
    if (r == MB_OK && (owned.out_of_memory || next.out_of_memory))
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    if (r == MB_OK)
        r = write_file_atomic(dir, dirfd, MB_OUTPUT_RECORD, &owned, err);
    if (r == MB_OK && unlinkat(dirfd, MB_OUTPUT_JOURNAL, 0) != 0 && errno != ENOENT)
        r = mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: cannot remove: %s", dir, MB_OUTPUT_JOURNAL, strerror(errno));
    if (r == MB_OK) {
        fsync(dirfd);
        if (staging[0])
            remove_tree_at(dirfd, staging, 2);
    }
    record_free(&next);
    free(owned.s);
    return r;
}

/* Finishes the journal of the locked folder, if there is one. */
static mb_result recover_locked(const char *dir, int dirfd, mb_error *err)
{
    int missing;
    char *journal = read_text(dirfd, MB_OUTPUT_JOURNAL, &missing);
    if (!journal)
        return missing ? MB_OK
                       : mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: cannot read the interrupted commit", dir,
                                      MB_OUTPUT_JOURNAL);
    mb_result r = roll_forward(dir, dirfd, journal, err);
    free(journal);
    return r;
}

mb_result mb_output_dir_recover(const char *dir, mb_error *err)
{
    struct stat st;
    char journal[PATH_MAX];
    /* Without a journal there is nothing to finish, and no lock to wait for. */
    if (!join(journal, sizeof journal, dir, MB_OUTPUT_JOURNAL) || lstat(journal, &st) != 0)
        return MB_OK;
    int fd = lock_dir(dir);
    if (fd < 0)
        return errno == ENOENT ? MB_OK
                               : mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot lock the folder: %s", dir, strerror(errno));
    mb_result r = recover_locked(dir, fd, err);
    close(fd);
    return r;
}

mb_output_owner mb_output_dir_owner(const char *dir, const char *name, char group[64])
{
    if (group)
        group[0] = 0;
    char path[PATH_MAX];
    struct stat st;
    if (!join(path, sizeof path, dir, name) || lstat(path, &st) != 0)
        return MB_OUTPUT_ABSENT;
    if (!S_ISREG(st.st_mode))
        return MB_OUTPUT_FOREIGN;
    int dirfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dirfd < 0)
        return MB_OUTPUT_FOREIGN;
    record rec;
    record_read(dirfd, &rec);
    close(dirfd);
    const owned_file *f = record_find(&rec, name);
    mb_output_owner own = MB_OUTPUT_FOREIGN;
    uint64_t h = 0, size = 0;
    if (f) {
        own = (uint64_t)st.st_size == f->size && mb_output_file_hash(path, &h, &size, NULL) == MB_OK &&
                      h == f->hash && size == f->size
                  ? MB_OUTPUT_OWNED
                  : MB_OUTPUT_CHANGED;
        if (group)
            snprintf(group, 64, "%s", f->group);
    }
    record_free(&rec);
    return own;
}

/* ---------------------------------------------------------------- the set */

typedef struct set_file {
    char *name, *staged;
    unsigned flags;
    uint64_t hash, size;
    int present; /* written into the staging folder */
} set_file;

struct mb_output_set {
    char dir[PATH_MAX];
    char staging[PATH_MAX]; /* dir/.maskbake-PID-XXXXXX */
    const char *staging_name;
    int staging_fd; /* held locked while the set lives: a sweeper can tell a live one */
    char group[GROUP_MAX];
    int force, keep_stale, committed;
    char force_hint[128]; /* the options' hint, "": the default */
    set_file *files;
    size_t count, cap;
};

mb_result mb_output_set_begin(const char *dir, const mb_output_set_options *opts, mb_output_set **out,
                              mb_error *err)
{
    *out = NULL;
    static const mb_output_set_options defaults = {0};
    if (!opts)
        opts = &defaults;
    const char *group = opts->group ? opts->group : "bake";
    if (!plain_group(group))
        return mb_error_set(err, MB_ERR_USAGE, "%s: '%s' is not a name for an output set", dir, group);
    mb_output_set *s = calloc(1, sizeof *s);
    if (!s)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    s->staging_fd = -1;
    snprintf(s->group, sizeof s->group, "%s", group);
    s->force = opts->force;
    snprintf(s->force_hint, sizeof s->force_hint, "%s", opts->force_hint ? opts->force_hint : "");
    s->keep_stale = opts->keep_stale;
    char near[PATH_MAX];
    mb_result r = MB_OK;
    if (snprintf(s->dir, sizeof s->dir, "%s", dir) >= (int)sizeof s->dir || !join(near, sizeof near, dir, "x"))
        r = mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", dir);
    if (r == MB_OK && (r = mb_private_dir_create(near, s->staging, sizeof s->staging, err)) != MB_OK) {
        /* "cannot create a private folder beside DIR/x": say it of the folder */
        mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create a staging folder: %s", dir,
                     strstr(err->message, ": ") ? strrchr(err->message, ':') + 2 : "error");
    }
    if (r != MB_OK) {
        free(s);
        return r;
    }
    s->staging_name = strrchr(s->staging, '/') + 1;
    if ((s->staging_fd = open(s->staging, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC)) >= 0)
        flock(s->staging_fd, LOCK_EX | LOCK_NB);
    *out = s;
    return MB_OK;
}

const char *mb_output_set_staging(const mb_output_set *s)
{
    return s->staging;
}

mb_result mb_output_set_add(mb_output_set *s, const char *name, unsigned flags, const char **staged, mb_error *err)
{
    if (staged)
        *staged = NULL;
    if (!plain_name(name))
        return mb_error_set(err, MB_ERR_USAGE, "%s/%s: not a file name an output set can hold", s->dir, name);
    for (size_t i = 0; i < s->count; ++i)
        if (!strcmp(s->files[i].name, name)) {
            s->files[i].flags |= flags;
            if (staged)
                *staged = s->files[i].staged;
            return MB_OK;
        }
    if (s->count == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 16;
        set_file *grown = realloc(s->files, cap * sizeof *grown);
        if (!grown)
            return mb_error_set(err, MB_ERR_NOMEM, "out of memory");
        s->files = grown;
        s->cap = cap;
    }
    set_file *f = &s->files[s->count];
    memset(f, 0, sizeof *f);
    f->flags = flags;
    size_t len = strlen(s->staging) + strlen(name) + 2;
    if (!(f->name = strdup(name)) || !(f->staged = malloc(len))) {
        free(f->name);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    }
    snprintf(f->staged, len, "%s/%s", s->staging, name);
    ++s->count;
    if (staged)
        *staged = f->staged;
    return MB_OK;
}

FILE *mb_output_set_fopen(mb_output_set *s, const char *name, unsigned flags, mb_error *err)
{
    const char *staged;
    if (mb_output_set_add(s, name, flags, &staged, err) != MB_OK)
        return NULL;
    int fd = mb_file_create_new(staged, err);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (fd >= 0 && !f) {
        close(fd);
        mb_error_set(err, MB_ERR_NOMEM, "%s/%s: cannot open: %s", s->dir, name, strerror(errno));
    }
    return f;
}

/* Step 2: hashes and syncs each staged file, and checks its destination against the record. */
static mb_result check_files(mb_output_set *s, int dirfd, const record *old, mb_error *err)
{
    for (size_t i = 0; i < s->count; ++i) {
        set_file *f = &s->files[i];
        int fd = open(f->staged, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
        if (fd < 0) {
            if (errno == ENOENT)
                continue; /* added, never written */
            return mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: cannot read the staged file: %s", s->dir, f->name,
                                strerror(errno));
        }
        mb_result r = hash_fd(fd, f->name, &f->hash, &f->size, err);
        if (r == MB_OK && fsync(fd) != 0)
            r = mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: cannot write: %s", s->dir, f->name, strerror(errno));
        close(fd);
        if (r != MB_OK)
            return r;
        f->present = 1;
        struct stat st;
        if (fstatat(dirfd, f->name, &st, AT_SYMLINK_NOFOLLOW) != 0)
            continue; /* nothing there */
        if (S_ISDIR(st.st_mode))
            return mb_error_set(err, MB_ERR_OUTPUT, "%s/%s: is a directory", s->dir, f->name);
        if (s->force || (f->flags & MB_OUTPUT_FILE_FORCE))
            continue;
        const owned_file *o = record_find(old, f->name);
        uint64_t h = 0, size = 0;
        int ofd = S_ISREG(st.st_mode) && o ? openat(dirfd, f->name, O_RDONLY | O_NOFOLLOW | O_CLOEXEC) : -1;
        int owned = ofd >= 0 && hash_fd(ofd, f->name, &h, &size, NULL) == MB_OK && h == o->hash && size == o->size;
        if (ofd >= 0)
            close(ofd);
        if (!owned)
            return mb_error_set(err, MB_ERR_OUTPUT,
                                o && S_ISREG(st.st_mode)
                                    ? "%s/%s: changed since the maskbake run that wrote it (its bytes are not those "
                                      "recorded in " MB_OUTPUT_RECORD "); %s to replace it"
                                    : "%s/%s: exists and maskbake did not write it (" MB_OUTPUT_RECORD
                                      " does not list it); %s to replace it",
                                s->dir, f->name, s->force_hint[0] ? s->force_hint : MB_OUTPUT_FORCE_HINT);
    }
    return MB_OK;
}

static const set_file *set_find(const mb_output_set *s, const char *name)
{
    for (size_t i = 0; i < s->count; ++i)
        if (s->files[i].present && !strcmp(s->files[i].name, name))
            return &s->files[i];
    return NULL;
}

mb_result mb_output_set_commit(mb_output_set *s, mb_error *err)
{
    if (s->committed)
        return mb_error_set(err, MB_ERR_USAGE, "%s: the output set was committed already", s->dir);
    int dirfd = lock_dir(s->dir);
    if (dirfd < 0)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot lock the folder: %s", s->dir, strerror(errno));
    record old = {0};
    text journal = {0};
    mb_result r = recover_locked(s->dir, dirfd, err);
    if (r == MB_OK) {
        sweep_orphans(dirfd);
        record_read(dirfd, &old);
        r = check_files(s, dirfd, &old, err);
    }
    if (r == MB_OK) {
        text_add(&journal, "%sstaging %s\n", JOURNAL_HEADER, s->staging_name);
        for (size_t i = 0; i < s->count; ++i)
            if (s->files[i].present)
                text_add(&journal, "move %s\n", s->files[i].name);
        for (size_t i = 0; i < old.count; ++i) {
            const owned_file *o = &old.files[i];
            if (strcmp(o->group, s->group) || set_find(s, o->name))
                continue;
            if (!s->keep_stale)
                text_owned(&journal, "remove ", o);
        }
        /* The new record: every other group's files this set does not replace, the group's kept
         * stale files, then this set's. */
        for (size_t i = 0; i < old.count; ++i) {
            const owned_file *o = &old.files[i];
            if (!set_find(s, o->name) && (strcmp(o->group, s->group) || s->keep_stale))
                text_owned(&journal, "owned ", o);
        }
        for (size_t i = 0; i < s->count; ++i)
            if (s->files[i].present) {
                owned_file f = {{0}, s->files[i].hash, s->files[i].size, s->files[i].name};
                snprintf(f.group, sizeof f.group, "%s", s->group);
                text_owned(&journal, "owned ", &f);
            }
        text_add(&journal, "end\n");
        if (journal.out_of_memory || old.out_of_memory)
            r = mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    }
    /* The commit point: from here on the set is the folder's, or the next run's to finish. */
    if (r == MB_OK && (r = write_file_atomic(s->dir, dirfd, MB_OUTPUT_JOURNAL, &journal, err)) == MB_OK) {
        s->committed = 1;
        r = roll_forward(s->dir, dirfd, journal.s, err);
    }
    record_free(&old);
    free(journal.s);
    close(dirfd); /* the lock goes with it */
    return r;
}

void mb_output_set_release(mb_output_set *s)
{
    if (!s)
        return;
    if (s->staging_name) {
        char parent[PATH_MAX];
        snprintf(parent, sizeof parent, "%.*s", (int)(s->staging_name - 1 - s->staging), s->staging);
        int pfd = open(parent, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        /* after a commit its roll-forward removed it, unless the roll-forward failed: then the
         * journal still names it, and the next run needs what is left inside */
        struct stat st;
        int pending = s->committed && pfd >= 0 && fstatat(pfd, MB_OUTPUT_JOURNAL, &st, AT_SYMLINK_NOFOLLOW) == 0;
        if (pfd >= 0 && !pending)
            remove_tree_at(pfd, s->staging_name, 2);
        if (pfd >= 0)
            close(pfd);
    }
    if (s->staging_fd >= 0)
        close(s->staging_fd);
    for (size_t i = 0; i < s->count; ++i) {
        free(s->files[i].name);
        free(s->files[i].staged);
    }
    free(s->files);
    free(s);
}
