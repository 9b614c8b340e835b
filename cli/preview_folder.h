/* preview_folder.h - the preview sheet of a bake's output folder, from the files its
 * report.json lists: one piece that `maskbake preview DIR` and `maskbake bake --preview` (on its
 * staging folder, before the files move into place) both call. */
#ifndef MB_CLI_PREVIEW_FOLDER_H
#define MB_CLI_PREVIEW_FOLDER_H

#include "maskbake/output.h"
#include "maskbake/preview.h"

#include <limits.h>

#define MB_PREVIEW_FOLDER_MAX_DIFFS 16

typedef struct mb_preview_folder_options {
    const char *out;              /* the sheet; NULL: DIR/preview.png */
    const char *title_dir;        /* the folder named in the sheet's title; NULL: DIR */
    int tile;                     /* 0: MB_PREVIEW_DEFAULT_TILE */
    const mb_mesh *low_mesh;      /* the low poly whose UV edges are drawn, or NULL ... */
    const char *low;              /* ... this mesh, or NULL: report.json's inputs.low when it exists,
                                     else DIR/model.gltf or .glb, else no wireframe (warned) */
    const char *const *diffs;     /* compare difference images, at most MB_PREVIEW_FOLDER_MAX_DIFFS */
    int diff_count;
    const mb_preview_plane *planes; /* in-memory coverage, misses, heat maps (a bake's result) */
    int plane_count;
    int force;                    /* replace a file at out that is no sheet nor listed output */
    const char *command;          /* names the command in warnings ("preview", "bake") */
    mb_output_stage *stage;       /* when given, the sheet is staged there for out (the caller commits
                                     it, maskbake/output.h); NULL: written at out itself (a bake's
                                     --preview, whose out is inside its own staging folder) */
    char *staged_path;            /* with stage, may be NULL: PATH_MAX bytes that get where the sheet
                                     was written */
} mb_preview_folder_options;

/* The flags `maskbake preview` and `maskbake report` share, as getopt_long values; a command's
 * own flags start at MB_PREVIEW_FLAG_OWN. */
enum { MB_PREVIEW_FLAG_OUT = 256, MB_PREVIEW_FLAG_TILE, MB_PREVIEW_FLAG_LOW, MB_PREVIEW_FLAG_FORCE, MB_PREVIEW_FLAG_OWN };

typedef struct mb_preview_folder_flags {
    const char *out, *low;        /* --out, --low; NULL when not given */
    long tile;                    /* --tile; set MB_PREVIEW_DEFAULT_TILE first */
    int force;                    /* --force */
} mb_preview_folder_flags;

/* Applies getopt_long's value c (with arg) when it is one of the shared flags: returns 1 when
 * it was (*code set to 2 after printing the usage error for a bad --tile), 0 when it is not. */
int mb_preview_folder_flag(const char *command, int c, const char *arg, mb_preview_folder_flags *flags, int *code);

/* The operand of `maskbake preview` and `maskbake report`: exactly one argument from first on,
 * an existing folder, and low (--low, may be NULL) an existing file. Returns 0 with *dir set,
 * else prints the one-line error and returns the exit code (2 usage, 3 input). */
int mb_preview_folder_operand(const char *command, int argc, char **argv, int first, const char *low,
                              const char **dir);

/* Reads DIR/report.json, draws the sheet of the images it lists (found in DIR by name; listed
 * but missing ones are warned about and left out) and writes it (mb_preview_write). The output
 * never lands on a file it reads. out_path (PATH_MAX, may be NULL) receives the sheet's path
 * (out, whether written there or staged for it),
 * sheet (may be NULL) its layout, which the caller releases with mb_preview_sheet_free (also
 * after a failure; zeroed when nothing was laid out). MB_ERR_INPUT when DIR has no maskbake report.json or an image
 * or the mesh cannot be read, MB_ERR_OUTPUT when the sheet cannot be written. */
mb_result mb_preview_folder(const char *dir, const mb_preview_folder_options *opts, char *out_path,
                            mb_preview_sheet *sheet, mb_error *err);

#endif
