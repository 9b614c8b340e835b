/* stop.c - the stop signals of cli/stop.h: one flag, set by the handler, read by the command. */
#define _POSIX_C_SOURCE 200809L
#include "cli/stop.h"

#include <stdatomic.h>
#include <string.h>

/* The one piece of process-wide state a signal handler can reach: written only there (a
 * lock-free atomic may be), read by the command's threads. */
static atomic_int stop_signal;

static void on_stop(int sig)
{
    atomic_store(&stop_signal, sig);
}

void mb_stop_install(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    const int signals[] = {SIGTERM, SIGINT, SIGHUP, SIGPIPE};
    for (size_t i = 0; i < sizeof signals / sizeof signals[0]; ++i)
        sigaction(signals[i], &sa, NULL);
}

int mb_stop_signal(void)
{
    return atomic_load(&stop_signal);
}

int mb_stop_requested(void *user)
{
    (void)user;
    return atomic_load(&stop_signal) != 0;
}

void mb_stop_blockable(sigset_t *set)
{
    sigaddset(set, SIGTERM);
    sigaddset(set, SIGINT);
    sigaddset(set, SIGHUP);
}
