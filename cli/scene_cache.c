/* scene_cache.c - a batch's shared high polys and scenes (cli/scene_cache.h). Loads and builds
 * run outside the lock; other jobs wanting the same entry wait on the condition variable. */
#define _XOPEN_SOURCE 700
#include "cli/scene_cache.h"

#include "maskbake/job.h"
#include "cli/cli.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

enum { PENDING, READY, FAILED };

struct cached_mesh {
    struct stat st;
    mb_mesh mesh;
    size_t bytes;
    int users; /* entries that use it, building ones included */
    int state;
    int texture_uvs; /* loaded with its textures' UV sets (mb_bake_reads_high_textures) */
};

struct scene_cache_entry {
    cached_mesh *mesh;
    mb_bake_options shape; /* the options it was built for (what mb_bake_options_same_scene reads) */
    mb_high_scene *scene;
    size_t bytes;
    int refs;
    int state;
    uint64_t last_used;
};

static int same_file(const struct stat *a, const struct stat *b)
{
    return a->st_dev == b->st_dev && a->st_ino == b->st_ino && a->st_size == b->st_size &&
           a->st_mtim.tv_sec == b->st_mtim.tv_sec && a->st_mtim.tv_nsec == b->st_mtim.tv_nsec;
}

static size_t mesh_bytes(const mb_mesh *m)
{
    const size_t v = m->vertex_count, t = m->triangle_count;
    return v * 3 * sizeof(double) + (m->normals ? v * 3 * sizeof(float) : 0) +
           (m->face_normals ? t * 3 * sizeof(float) : 0) +
           (m->colors ? v * 4 * sizeof(float) : 0) + t * 3 * sizeof(uint32_t) + (m->uvs ? t * 6 * sizeof(float) : 0) +
           (m->triangle_materials ? t * sizeof(uint32_t) : 0) + m->material_count * sizeof(mb_material);
}

void scene_cache_init(scene_cache *c, int slots, size_t max_bytes)
{
    memset(c, 0, sizeof *c);
    pthread_mutex_init(&c->lock, NULL);
    pthread_cond_init(&c->changed, NULL);
    c->slots = slots < 1 ? 1 : slots > SCENE_CACHE_MAX_SLOTS ? SCENE_CACHE_MAX_SLOTS : slots;
    c->max_bytes = max_bytes;
}

/* Removes e (lock held), and its mesh when no other entry uses it. */
static void drop_entry(scene_cache *c, scene_cache_entry *e)
{
    for (int i = 0; i < c->entry_count; ++i)
        if (c->entries[i] == e) {
            c->entries[i] = c->entries[--c->entry_count];
            break;
        }
    mb_high_scene_free(e->scene);
    if (--e->mesh->users == 0) {
        mb_mesh_free(&e->mesh->mesh);
        free(e->mesh);
    }
    free(e);
}

/* Frees idle entries, least recently used first, until the ready ones fit the bounds (lock
 * held). Entries in use stay whatever they cost. */
static void evict(scene_cache *c)
{
    for (;;) {
        size_t total = 0;
        int ready = 0;
        scene_cache_entry *oldest = NULL;
        for (int i = 0; i < c->entry_count; ++i) {
            scene_cache_entry *e = c->entries[i];
            if (e->state != READY)
                continue;
            ++ready;
            total += e->bytes;
            int mesh_counted = 0;
            for (int j = 0; j < i && !mesh_counted; ++j)
                mesh_counted = c->entries[j]->mesh == e->mesh && c->entries[j]->state == READY;
            total += mesh_counted ? 0 : e->mesh->bytes;
            if (!e->refs && (!oldest || e->last_used < oldest->last_used))
                oldest = e;
        }
        if ((ready <= c->slots && total <= c->max_bytes) || !oldest)
            return;
        drop_entry(c, oldest);
    }
}

scene_cache_entry *scene_cache_acquire(scene_cache *c, const char *path, const mb_bake_options *opts)
{
    struct stat st;
    if (!path || stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return NULL;
    pthread_mutex_lock(&c->lock);
    scene_cache_entry *e = NULL;
    cached_mesh *m = NULL;
    for (;;) {
        scene_cache_entry *found = NULL;
        m = NULL;
        for (int i = 0; i < c->entry_count; ++i) {
            scene_cache_entry *x = c->entries[i];
            /* A mesh loaded with its textures' UV sets serves every job; one without, the jobs
             * that read no texture, and every job once it is loaded and has no texture at all. */
            if (!same_file(&x->mesh->st, &st) || x->mesh->state == FAILED ||
                (x->mesh->texture_uvs < mb_bake_reads_high_textures(opts) &&
                 (x->mesh->state != READY || x->mesh->mesh.texture_file_count)))
                continue;
            m = x->mesh;
            if (x->state != FAILED && mb_bake_options_same_scene(&x->shape, opts))
                found = x;
        }
        if (found && found->state == READY) {
            ++found->refs;
            found->last_used = ++c->clock;
            ++c->uses;
            pthread_mutex_unlock(&c->lock);
            return found;
        }
        if (!found)
            break;
        pthread_cond_wait(&c->changed, &c->lock); /* another job is building it */
    }
    const int load = !m;
    if (c->entry_count == (int)(sizeof c->entries / sizeof c->entries[0]) || !(e = calloc(1, sizeof *e)) ||
        (load && !(m = calloc(1, sizeof *m)))) {
        free(e);
        pthread_mutex_unlock(&c->lock);
        return NULL; /* no room: the job bakes alone */
    }
    if (load) {
        m->st = st;
        m->state = PENDING;
        m->texture_uvs = mb_bake_reads_high_textures(opts);
    }
    ++m->users;
    e->mesh = m;
    e->shape = *opts;
    e->shape.progress = NULL, e->shape.cancel = NULL, e->shape.cage = NULL, e->shape.scene = NULL;
    e->refs = 1;
    e->state = PENDING;
    c->entries[c->entry_count++] = e;
    pthread_mutex_unlock(&c->lock);

    mb_error err = {{0}};
    if (load) {
        /* As `maskbake bake` loads a high poly: no UVs required, set 0; its UVs are not read, its
         * textures' UV sets when a material signal reads them. Its warnings are said once, on the
         * batch's stderr, not in each job's log. */
        mb_load_options lo = {.threads = opts->threads, .flat_shading = 1, .skip_uvs = 1,
                              .texture_uvs = m->texture_uvs, .warning = mb_cli_load_warning,
                              .warning_user = (void *)"batch"};
        mb_mesh mesh = {0};
        const int ok = mb_mesh_load(path, &lo, &mesh, &err) == MB_OK;
        pthread_mutex_lock(&c->lock);
        m->mesh = mesh;
        m->bytes = mesh_bytes(&mesh);
        m->state = ok ? READY : FAILED;
        c->loads += ok;
        pthread_cond_broadcast(&c->changed);
    } else {
        pthread_mutex_lock(&c->lock);
        while (m->state == PENDING)
            pthread_cond_wait(&c->changed, &c->lock);
    }
    const int mesh_ok = m->state == READY;
    pthread_mutex_unlock(&c->lock);
    mb_high_scene *scene = NULL;
    const int built = mesh_ok && mb_high_scene_build(&m->mesh, opts, &scene, &err) == MB_OK;
    pthread_mutex_lock(&c->lock);
    if (!built) {
        drop_entry(c, e);
        e = NULL;
    } else {
        e->scene = scene;
        e->bytes = mb_high_scene_bytes(scene);
        e->state = READY;
        e->last_used = ++c->clock;
        ++c->builds;
        ++c->uses;
        evict(c);
    }
    pthread_cond_broadcast(&c->changed);
    pthread_mutex_unlock(&c->lock);
    return e;
}

const mb_mesh *scene_cache_mesh(const scene_cache_entry *e)
{
    return &e->mesh->mesh;
}

const mb_high_scene *scene_cache_scene(const scene_cache_entry *e)
{
    return e->scene;
}

void scene_cache_release(scene_cache *c, scene_cache_entry *e)
{
    if (!e)
        return;
    pthread_mutex_lock(&c->lock);
    --e->refs;
    e->last_used = ++c->clock;
    evict(c);
    pthread_mutex_unlock(&c->lock);
}

void scene_cache_free(scene_cache *c)
{
    while (c->entry_count)
        drop_entry(c, c->entries[0]);
    pthread_cond_destroy(&c->changed);
    pthread_mutex_destroy(&c->lock);
}
