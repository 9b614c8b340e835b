/* stop.h - how a command that writes an output set is stopped by a signal (CLI only).
 *
 * SIGTERM, SIGINT, SIGHUP and SIGPIPE only record the signal; the command polls it, stops its
 * bake at the next tile (mb_bake_options.cancel), removes what it staged and exits 1, as
 * `maskbake batch` does on SIGTERM. SIGPIPE is among them because a reader that closes the
 * pipe (`maskbake bake --progress json ... 2>&1 | head -1`) would otherwise kill the process in
 * the middle of a write, leaving its staging folder and, for a batch, no batch.json.
 */
#ifndef MB_CLI_STOP_H
#define MB_CLI_STOP_H

#include <signal.h>

/* Installs the handlers (SA_RESTART, so other system calls go on). Call once, from main, before
 * any thread starts. */
void mb_stop_install(void);

/* The signal that asked the process to stop, or 0. Safe from any thread. */
int mb_stop_signal(void);

/* An mb_bake_options.cancel (user is unused): nonzero once a stop signal arrived. */
int mb_stop_requested(void *user);

/* Adds the signals the handlers take to set (those a thread that must not be interrupted
 * blocks; SIGPIPE is not among them: it goes to the thread whose write failed). */
void mb_stop_blockable(sigset_t *set);

#endif
