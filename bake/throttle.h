/* throttle.h - forwards progress to a mb_progress_fn from one thread at a time, at most about
 * ten times a second, whichever thread happens to make progress (internal to bake/). */
#ifndef MB_BAKE_THROTTLE_H
#define MB_BAKE_THROTTLE_H

#include "maskbake.h"

#include <stdatomic.h>

typedef struct mb_throttle {
    mb_progress_fn fn;
    void *user;
    const char *stage;
    double start;      /* stage start, mb_seconds_now() */
    double last;       /* time of the last call; only touched by the thread holding busy */
    double reported;   /* highest fraction passed on; likewise */
    atomic_flag busy;
} mb_throttle;

/* Starts a stage; fn may be NULL (then every call is a no-op). Not thread-safe itself. */
static inline void mb_throttle_start(mb_throttle *t, mb_progress_fn fn, void *user, const char *stage)
{
    t->fn = fn;
    t->user = user;
    t->stage = stage;
    t->start = mb_seconds_now();
    t->last = -1e30;
    t->reported = 0;
    atomic_flag_clear(&t->busy);
}

/* Reports fraction if no other thread is reporting and 0.1 s passed since the last report;
 * force reports regardless of the interval (stage ends). Safe to call from any thread. Threads
 * read their counts in any order, so the fraction passed on never goes below one already
 * reported: progress is monotone within a stage. */
static inline void mb_throttle_report(mb_throttle *t, double fraction, int force)
{
    if (!t->fn || atomic_flag_test_and_set(&t->busy))
        return;
    double now = mb_seconds_now();
    if (force || now - t->last >= 0.1) {
        t->last = now;
        double f = fraction > 1 ? 1 : fraction;
        if (f > t->reported)
            t->reported = f;
        t->fn(t->user, t->stage, t->reported, now - t->start);
    }
    atomic_flag_clear(&t->busy);
}

#endif
