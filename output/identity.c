/* identity.c - the identity of a bake (maskbake/output.h): every file it reads hashed once through
 * the run's record (core/file_digest.h), the references each mesh names (mesh/references.h),
 * the settings and the build, combined in one fixed order. */
#define _GNU_SOURCE /* dladdr1 */
#include "maskbake/output.h"

#include "mesh/mesh_format.h"
#include "mesh/references.h"
#include "pack/image_module.h"

#include <dlfcn.h>
#include <elf.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <link.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

const char *mb_identity_role_name(mb_identity_role role)
{
    static const char *const names[MB_IDENTITY_ROLE_COUNT] = {"low", "high", "cage", "image"};
    return role >= 0 && role < MB_IDENTITY_ROLE_COUNT ? names[role] : "unknown";
}

void mb_identity_free(mb_identity *id)
{
    for (size_t i = 0; i < id->file_count; ++i)
        free(id->files[i].path);
    free(id->files);
    memset(id, 0, sizeof *id);
}

/* The XXH3-64 of what runs of the ELF file at path: its program headers and the file bytes of its
 * PT_LOAD segments (code, data, the ELF header and the build-id note among them), in order.
 * The debug sections, most of a RelWithDebInfo binary (10 of its 12 MB), are never loaded and
 * change nothing that runs, so they are left out: an up-to-date --skip-unchanged then reads
 * 1.5 MB of the binary instead of all of it. Anything but a 64-bit ELF of this byte order, or
 * one whose headers do not fit the file, is hashed whole (mb_file_hash). */
static mb_result hash_loaded_segments(const char *path, mb_file_digests *digests, uint64_t *hash, mb_error *err)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    struct stat st;
    Elf64_Ehdr eh;
    Elf64_Phdr *ph = NULL;
    int elf = fd >= 0 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode) &&
              pread(fd, &eh, sizeof eh, 0) == (ssize_t)sizeof eh && !memcmp(eh.e_ident, ELFMAG, SELFMAG) && eh.e_ident[EI_CLASS] == ELFCLASS64 &&
              eh.e_ident[EI_DATA] == (__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ ? ELFDATA2LSB : ELFDATA2MSB) &&
              eh.e_phentsize == sizeof *ph && eh.e_phnum > 0 && eh.e_phnum < 4096 &&
              eh.e_phoff + (uint64_t)eh.e_phnum * sizeof *ph <= (uint64_t)st.st_size &&
              (ph = malloc(eh.e_phnum * sizeof *ph)) &&
              pread(fd, ph, eh.e_phnum * sizeof *ph, (off_t)eh.e_phoff) == (ssize_t)(eh.e_phnum * sizeof *ph);
    for (int i = 0; elf && i < eh.e_phnum; ++i)
        elf = ph[i].p_type != PT_LOAD || ph[i].p_offset + ph[i].p_filesz <= (uint64_t)st.st_size;
    enum { CHUNK = 1 << 20 };
    char *buf = elf ? malloc(CHUNK) : NULL;
    XXH3_state_t *state = buf ? XXH3_createState() : NULL;
    mb_result r = MB_OK;
    if (state) {
        XXH3_64bits_reset(state);
        XXH3_64bits_update(state, ph, eh.e_phnum * sizeof *ph);
        for (int i = 0; r == MB_OK && i < eh.e_phnum; ++i)
            for (uint64_t at = 0; ph[i].p_type == PT_LOAD && at < ph[i].p_filesz && r == MB_OK;) {
                const size_t want = ph[i].p_filesz - at < CHUNK ? (size_t)(ph[i].p_filesz - at) : CHUNK;
                const ssize_t got = pread(fd, buf, want, (off_t)(ph[i].p_offset + at));
                if (got <= 0)
                    r = mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path,
                                     got < 0 ? strerror(errno) : "shorter than its headers say");
                else
                    XXH3_64bits_update(state, buf, (size_t)got), at += (uint64_t)got;
            }
        *hash = XXH3_64bits_digest(state);
        XXH3_freeState(state);
    }
    free(buf);
    free(ph);
    if (fd >= 0)
        close(fd);
    return state ? r : mb_file_hash(path, digests, hash, err);
}

mb_result mb_identity_build(mb_file_digests *digests, uint64_t *build, mb_error *err)
{
    /* The object this very function is in: libmaskbake.so, or the executable it is linked
     * into, whose link-map name is empty (dladdr's dli_fname is then argv[0], which need not
     * be a path from here). */
    Dl_info info;
    struct link_map *map = NULL;
    const char *path = "/proc/self/exe";
    if (dladdr1((void *)(uintptr_t)&mb_identity_build, &info, (void **)&map, RTLD_DL_LINKMAP) && map &&
        map->l_name && map->l_name[0] == '/')
        path = map->l_name;
    uint64_t binary[2] = {0, 0};
    mb_result r = hash_loaded_segments(path, digests, &binary[0], err);
    if (r != MB_OK)
        return r;
    /* The OpenImageIO module writes every image: a rebuilt one is another build too. */
    char module[PATH_MAX];
    if (mb_image_module_file(module, sizeof module) &&
        (r = hash_loaded_segments(module, digests, &binary[1], err)) != MB_OK)
        return r;
    XXH3_state_t *st = XXH3_createState();
    if (!st)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory hashing the build");
    XXH3_64bits_reset(st);
    XXH3_64bits_update(st, MB_VERSION_STRING, sizeof MB_VERSION_STRING);
    XXH3_64bits_update(st, binary, sizeof binary);
    *build = XXH3_64bits_digest(st);
    XXH3_freeState(st);
    return MB_OK;
}

/* Appends a file to id; 0 when memory ran out. */
static int add_file(mb_identity *id, size_t *capacity, const char *path, mb_identity_role role, int referenced,
                    int present, uint64_t hash)
{
    if (id->file_count == *capacity) {
        size_t grown_capacity = *capacity ? 2 * *capacity : 8;
        mb_identity_file *grown = realloc(id->files, grown_capacity * sizeof *grown);
        if (!grown)
            return 0;
        id->files = grown;
        *capacity = grown_capacity;
    }
    char *copy = strdup(path);
    if (!copy)
        return 0;
    id->files[id->file_count++] = (mb_identity_file){copy, role, referenced, present, present ? hash : 0};
    return 1;
}

/* A referenced file's hash, or absent: a missing texture is the loader's to report (or to go
 * without), so it is no error here, only a part of the identity. */
static int hash_if_present(const char *path, mb_file_digests *digests, uint64_t *hash)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode) && mb_file_hash(path, digests, hash, NULL) == MB_OK;
}

/* The mesh at path and every file it references. */
static mb_result add_mesh(mb_identity *id, size_t *capacity, const char *path, mb_identity_role role,
                          mb_file_digests *digests, mb_error *err)
{
    if (!path)
        return MB_OK;
    /* What the loader would refuse, refused in its words (a FIFO is never opened). */
    struct stat st;
    const char *problem = stat(path, &st) == 0 ? mb_file_status_problem(&st) : NULL;
    if (problem)
        return mb_error_set(err, MB_ERR_INPUT, "%s: %s, not a mesh file", path, problem);
    uint64_t hash = 0;
    mb_result r = mb_file_hash(path, digests, &hash, err);
    if (r != MB_OK)
        return r;
    if (!add_file(id, capacity, path, role, 0, 1, hash))
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory for the bake's identity");
    mb_mesh_references refs = {0};
    r = mb_mesh_references_list(path, digests, &refs, err);
    for (size_t i = 0; r == MB_OK && i < refs.count; ++i) {
        uint64_t h = 0;
        const int present = hash_if_present(refs.items[i].path, digests, &h);
        if (!add_file(id, capacity, refs.items[i].path, role, 1, present, h))
            r = mb_error_set(err, MB_ERR_NOMEM, "out of memory for the bake's identity");
    }
    mb_mesh_references_free(&refs);
    return r;
}

uint64_t mb_identity_combine(const mb_identity *id)
{
    XXH3_state_t *st = XXH3_createState();
    if (!st)
        return 0;
    static const char tag[] = "maskbake identity 1";
    XXH3_64bits_reset(st);
    XXH3_64bits_update(st, tag, sizeof tag);
    XXH3_64bits_update(st, &id->build, sizeof id->build);
    XXH3_64bits_update(st, &id->settings, sizeof id->settings);
    const uint64_t count = id->file_count;
    XXH3_64bits_update(st, &count, sizeof count);
    for (size_t i = 0; i < id->file_count; ++i) {
        const mb_identity_file *f = &id->files[i];
        const unsigned char kind[3] = {(unsigned char)f->role, (unsigned char)f->referenced,
                                       (unsigned char)f->present};
        XXH3_64bits_update(st, kind, sizeof kind);
        XXH3_64bits_update(st, &f->hash, sizeof f->hash);
    }
    const uint64_t h = XXH3_64bits_digest(st);
    XXH3_freeState(st);
    return h;
}

mb_result mb_identity_compute(const mb_identity_options *o, mb_identity *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    size_t capacity = 0;
    mb_result r = MB_OK;
    out->build = o->build;
    if (!out->build)
        r = mb_identity_build(o->digests, &out->build, err);
    const char *settings = o->settings ? o->settings : "";
    out->settings = XXH3_64bits(settings, strlen(settings));
    const char *meshes[3] = {o->low, o->high, o->cage};
    for (int m = 0; m < 3 && r == MB_OK; ++m)
        r = add_mesh(out, &capacity, meshes[m], (mb_identity_role)(MB_IDENTITY_LOW + m), o->digests, err);
    for (size_t i = 0; i < o->image_count && r == MB_OK; ++i) {
        uint64_t hash = 0;
        if (!o->images[i])
            continue;
        if ((r = mb_file_hash(o->images[i], o->digests, &hash, err)) == MB_OK &&
            !add_file(out, &capacity, o->images[i], MB_IDENTITY_IMAGE, 0, 1, hash))
            r = mb_error_set(err, MB_ERR_NOMEM, "out of memory for the bake's identity");
    }
    if (r == MB_OK)
        out->hash = mb_identity_combine(out);
    else
        mb_identity_free(out);
    return r;
}

/* "the high poly high.obj", "low.mtl (which the low poly references)". */
static void describe(const mb_identity_file *f, char *out, size_t size)
{
    static const char *const what[MB_IDENTITY_ROLE_COUNT] = {"the low poly", "the high poly", "the cage",
                                                             "the source image"};
    const char *role = f->role >= 0 && f->role < MB_IDENTITY_ROLE_COUNT ? what[f->role] : "the input";
    if (f->referenced)
        snprintf(out, size, "%s (which %s references)", f->path, role);
    else
        snprintf(out, size, "%s %s", role, f->path);
}

int mb_identity_difference(const mb_identity *was, const mb_identity *now, char *why, size_t why_size)
{
    char a[1024], b[1024], text[2200];
    text[0] = 0;
    const size_t n = was->file_count < now->file_count ? was->file_count : now->file_count;
    for (size_t i = 0; i < n && !text[0]; ++i) {
        const mb_identity_file *x = &was->files[i], *y = &now->files[i];
        if (x->role != y->role || x->referenced != y->referenced) {
            describe(x, a, sizeof a);
            describe(y, b, sizeof b);
            snprintf(text, sizeof text, "%s stands where %s did", b, a);
        } else if (x->present != y->present) {
            describe(y, b, sizeof b);
            snprintf(text, sizeof text, "%s %s", b, y->present ? "is there now, and was absent" : "is absent now");
        } else if (x->hash != y->hash) {
            describe(y, b, sizeof b);
            snprintf(text, sizeof text, "%s differs (xxh3 %016llx, was %016llx)", b, (unsigned long long)y->hash,
                     (unsigned long long)x->hash);
        }
    }
    if (!text[0] && was->file_count != now->file_count) {
        const mb_identity_file *extra = was->file_count > n ? &was->files[n] : &now->files[n];
        describe(extra, b, sizeof b);
        snprintf(text, sizeof text, "%s %s", b, was->file_count > n ? "is no longer read" : "is read now, and was not");
    }
    if (!text[0] && was->settings != now->settings)
        snprintf(text, sizeof text, "the settings differ");
    if (!text[0] && was->build != now->build)
        snprintf(text, sizeof text, "another build of maskbake (build %016llx, was %016llx)",
                 (unsigned long long)now->build, (unsigned long long)was->build);
    if (!text[0] && was->hash != now->hash)
        snprintf(text, sizeof text, "the identity differs (%016llx, was %016llx)", (unsigned long long)now->hash,
                 (unsigned long long)was->hash);
    if (why && why_size)
        snprintf(why, why_size, "%s", text);
    return text[0] != 0;
}
