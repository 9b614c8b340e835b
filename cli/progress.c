/* progress.c - the progress bar and JSON progress lines of `maskbake bake`. */
#define _POSIX_C_SOURCE 200809L
#include "cli/progress.h"

#include <math.h>
#include <string.h>
#include <unistd.h>

int mb_progress_parse(const char *text, mb_progress_mode *mode)
{
    static const struct { const char *name; mb_progress_mode mode; } names[] = {
        {"auto", MB_PROGRESS_AUTO}, {"tty", MB_PROGRESS_TTY},
        {"json", MB_PROGRESS_JSON}, {"none", MB_PROGRESS_NONE}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i)
        if (!strcmp(text, names[i].name)) {
            *mode = names[i].mode;
            return 1;
        }
    return 0;
}

void mb_progress_stream_line(mb_progress_stream *s, const char *line)
{
    pthread_mutex_lock(&s->lock);
    fprintf(s->out, "%s\n", line);
    fflush(s->out);
    pthread_mutex_unlock(&s->lock);
}

void mb_progress_init(mb_progress *p, mb_progress_mode mode, FILE *out)
{
    memset(p, 0, sizeof *p);
    p->out = p->log = out;
    if (mode == MB_PROGRESS_AUTO)
        mode = isatty(fileno(out)) ? MB_PROGRESS_TTY : MB_PROGRESS_NONE;
    p->mode = mode;
}

void mb_progress_init_shared(mb_progress *p, mb_progress_stream *shared, const char *job, FILE *log)
{
    memset(p, 0, sizeof *p);
    p->mode = MB_PROGRESS_JSON;
    p->out = shared->out;
    p->log = log;
    p->shared = shared;
    /* JSON string escapes of the name (quotes, backslashes, control characters). */
    size_t n = 0;
    p->job[n++] = '"';
    for (const unsigned char *c = (const unsigned char *)job; *c && n + 8 < sizeof p->job; ++c) {
        if (*c == '"' || *c == '\\')
            n += (size_t)snprintf(p->job + n, sizeof p->job - n, "\\%c", *c);
        else if (*c < 0x20)
            n += (size_t)snprintf(p->job + n, sizeof p->job - n, "\\u%04x", *c);
        else
            p->job[n++] = (char)*c;
    }
    p->job[n++] = '"';
    p->job[n] = 0;
}

/* Remaining seconds by linear extrapolation, or a negative value while unknown. */
static double eta_seconds(double fraction, double elapsed)
{
    if (fraction <= 0 || elapsed <= 0)
        return -1;
    return elapsed * (1 - fraction) / fraction;
}

static void draw_bar(mb_progress *p, const char *stage, double fraction, double elapsed)
{
    if (p->line_open && strcmp(p->stage, stage)) {
        fputc('\n', p->out);
        p->line_open = 0;
    }
    snprintf(p->stage, sizeof p->stage, "%s", stage);
    enum { WIDTH = 30 };
    char bar[WIDTH + 1];
    int filled = (int)(fraction * WIDTH + 0.5);
    for (int i = 0; i < WIDTH; ++i)
        bar[i] = i < filled ? '#' : '.';
    bar[WIDTH] = 0;
    double eta = eta_seconds(fraction, elapsed);
    char eta_text[32] = "--:--";
    if (eta >= 0 && fraction < 1)
        snprintf(eta_text, sizeof eta_text, "%d:%02d", (int)(eta / 60), (int)fmod(eta, 60));
    else if (fraction >= 1)
        snprintf(eta_text, sizeof eta_text, "done");
    fprintf(p->out, "\r%-8s [%s] %3d%%  %6.1fs  ETA %-8s", stage, bar, (int)(fraction * 100),
            elapsed, eta_text);
    fflush(p->out);
    p->line_open = 1;
}

void mb_progress_update(void *user, const char *stage, double fraction, double elapsed_seconds)
{
    mb_progress *p = user;
    if (!p || p->mode == MB_PROGRESS_NONE)
        return;
    if (!(fraction >= 0))
        fraction = 0;
    if (fraction > 1)
        fraction = 1;
    if (p->mode == MB_PROGRESS_TTY) {
        draw_bar(p, stage, fraction, elapsed_seconds);
        return;
    }
    /* Stage names are fixed identifiers (no quoting needed). */
    double eta = eta_seconds(fraction, elapsed_seconds);
    char eta_text[32] = "null", line[320];
    if (eta >= 0)
        snprintf(eta_text, sizeof eta_text, "%.3f", eta);
    if (p->shared) {
        snprintf(line, sizeof line, "{\"event\":\"progress\",\"job\":%s,\"stage\":\"%s\",\"fraction\":%.4f,"
                 "\"elapsed\":%.3f,\"eta\":%s}", p->job, stage, fraction, elapsed_seconds, eta_text);
        mb_progress_stream_line(p->shared, line);
        return;
    }
    fprintf(p->out, "{\"stage\":\"%s\",\"fraction\":%.4f,\"elapsed\":%.3f,\"eta\":%s}\n", stage, fraction,
            elapsed_seconds, eta_text);
    fflush(p->out);
}

void mb_progress_finish(mb_progress *p)
{
    if (p->line_open) {
        fputc('\n', p->out);
        fflush(p->out);
        p->line_open = 0;
    }
}
