/* bake_groups.h - bake groups in `maskbake bake` and `maskbake plan`: the low and high parts
 * matched by name (mesh/parts.c), the grouped bake (bake/groups.c), and the "groups" list that
 * report.json and plan print. */
#ifndef MB_CLI_BAKE_GROUPS_H
#define MB_CLI_BAKE_GROUPS_H

#include "cli/bake_args.h"

#include <jansson.h>

enum { BAKE_GROUPS_OFF = 0, BAKE_GROUPS_NAME = 1 };

typedef struct bake_groups {
    mb_part_groups match;
    mb_bake_stats *stats; /* per group, after bake_groups_bake; NULL before */
} bake_groups;

/* Matches a's low and high polys' parts (a's suffixes and pairs); an error names the files.
 * High parts in no group are told on log as a warning (they occlude only). */
mb_result bake_groups_match(const bake_args *a, const mb_mesh *low, const mb_mesh *high, bake_groups *g,
                            FILE *log, mb_error *err);

/* Bakes the matched groups (mb_bake_grouped with a's AO scope) into res; g->stats gets each
 * group's figures. */
mb_result bake_groups_bake(const bake_args *a, const mb_mesh *low, const mb_mesh *high, bake_groups *g,
                           mb_bake_result *res, mb_error *err);

/* The "groups" object: ao_scope, the groups (name, low_parts, high_parts, triangles, and after a
 * bake their texels and resolved distances) and unmatched_high_parts. NULL when out of memory. */
json_t *bake_groups_json(const bake_args *a, const bake_groups *g, const mb_mesh *low, const mb_mesh *high);

void bake_groups_free(bake_groups *g);

#endif
