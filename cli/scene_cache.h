/* scene_cache.h - the high polys of a batch's jobs and their Embree scenes, each loaded and
 * built once, shared by the job threads (cli/cmd_batch.c).
 *
 * An entry is a high-poly file (identified by device, inode, size and mtime, so an edited file
 * is a new entry) with the scene options that shape its BVH (mb_bake_options_same_scene: today
 * the floor). Two entries of one file share its mesh. Bounded: at most `slots` scenes and
 * `max_bytes` of meshes and scenes together; an entry in use by a running job is never freed,
 * and the least recently used idle one goes first. A job that finds its entry being built waits
 * for it rather than building it again.
 */
#ifndef MB_CLI_SCENE_CACHE_H
#define MB_CLI_SCENE_CACHE_H

#include "maskbake.h"

#include <pthread.h>
#include <stdint.h>

#define SCENE_CACHE_MAX_SLOTS 64

typedef struct cached_mesh cached_mesh;
typedef struct scene_cache_entry scene_cache_entry;

typedef struct scene_cache {
    pthread_mutex_t lock;
    pthread_cond_t changed;     /* an entry became ready or failed */
    int slots;
    size_t max_bytes;
    scene_cache_entry *entries[SCENE_CACHE_MAX_SLOTS * 2]; /* ready, building and in use */
    int entry_count;
    uint64_t clock;             /* last_used stamps */
    int loads, builds, uses;    /* meshes loaded, scenes built, acquisitions that returned an entry */
} scene_cache;

/* An empty cache of at most slots (1..SCENE_CACHE_MAX_SLOTS) scenes and max_bytes bytes. */
void scene_cache_init(scene_cache *c, int slots, size_t max_bytes);

/* The entry for a bake of the high poly at path with opts (its threads load and build it; its
 * cancel may stop the build), holding a reference: found, waited for, or loaded and built here.
 * NULL when the file cannot be stat'ed, loaded or built: the job then loads it itself and
 * reports why in its own log. Thread-safe. */
scene_cache_entry *scene_cache_acquire(scene_cache *c, const char *path, const mb_bake_options *opts);

/* The entry's mesh and scene, valid while the reference is held. */
const mb_mesh *scene_cache_mesh(const scene_cache_entry *e);
const mb_high_scene *scene_cache_scene(const scene_cache_entry *e);

/* Drops the reference; an idle entry stays cached while the bounds allow. NULL is a no-op. */
void scene_cache_release(scene_cache *c, scene_cache_entry *e);

/* Frees every entry; no reference may be held. */
void scene_cache_free(scene_cache *c);

#endif
