/* progress.h - renders bake progress on stderr for `maskbake bake` (CLI only).
 *
 * Modes: tty draws one bar per stage with percent and ETA, redrawn in place with '\r';
 * json prints one line per update: {"stage":..,"fraction":..,"elapsed":..,"eta":..}
 * (eta in seconds, null while unknown); none prints nothing. auto is tty when the stream is a
 * terminal, else none, so logs of unattended runs stay clean.
 */
#ifndef MB_CLI_PROGRESS_H
#define MB_CLI_PROGRESS_H

#include "maskbake.h"

#include <pthread.h>
#include <stdio.h>

typedef enum mb_progress_mode {
    MB_PROGRESS_AUTO = 0,
    MB_PROGRESS_TTY,
    MB_PROGRESS_JSON,
    MB_PROGRESS_NONE
} mb_progress_mode;

/* A stream several bakes write JSON lines to (a batch's --progress=json on stderr): each line
 * is written whole under the lock, so lines of parallel jobs never interleave. */
typedef struct mb_progress_stream {
    FILE *out;
    pthread_mutex_t lock;
} mb_progress_stream;

/* Writes line and a newline to the stream under its lock, and flushes. */
void mb_progress_stream_line(mb_progress_stream *s, const char *line);

typedef struct mb_progress {
    mb_progress_mode mode;  /* resolved: never AUTO after mb_progress_init */
    FILE *out;
    FILE *log;              /* where the run's notes and warnings go (== out unless shared) */
    mb_progress_stream *shared; /* lines go here, tagged with job, instead of out; or NULL */
    char job[160];          /* the job's name as a JSON string (quoted), when shared */
    char stage[32];         /* stage of the bar being drawn (tty) */
    int line_open;          /* a tty bar is on screen without its newline */
} mb_progress;

/* Parses "tty", "json", "none" or "auto"; returns 0 for anything else. */
int mb_progress_parse(const char *text, mb_progress_mode *mode);

/* Sets up rendering to out (normally stderr), resolving AUTO by isatty; notes go to out too. */
void mb_progress_init(mb_progress *p, mb_progress_mode mode, FILE *out);

/* Sets up JSON lines on a shared stream, each {"event":"progress","job":JOB,"stage":..,
 * "fraction":..,"elapsed":..,"eta":..}; the run's notes go to log. */
void mb_progress_init_shared(mb_progress *p, mb_progress_stream *shared, const char *job, FILE *log);

/* An mb_progress_fn: user is the mb_progress. Prints one update of stage. */
void mb_progress_update(void *user, const char *stage, double fraction, double elapsed_seconds);

/* Ends an open tty line (call before printing anything else, and at exit). */
void mb_progress_finish(mb_progress *p);

#endif
