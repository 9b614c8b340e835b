/* batch_index.c - index.html of a `maskbake batch` run, next to its batch.json: one row per job
 * with its status, seconds, compare result and a link to its report.html
 * (report/report_html.h). */
#define _XOPEN_SOURCE 700
#include "report/report_html.h"

#include <jansson.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The path of target relative to the folder base (both absolute, resolved): "a/b" or "../x/y". */
static void relative_path(const char *base, const char *target, char *out, size_t n)
{
    size_t common = 0;
    for (size_t i = 0;; ++i) {
        const int end_b = base[i] == 0 || base[i] == '/', end_t = target[i] == 0 || target[i] == '/';
        if (end_b && end_t)
            common = i;
        if (base[i] != target[i] || !base[i])
            break;
    }
    size_t used = 0;
    for (const char *p = base + common; *p; ++p)
        if (*p == '/' && used + 4 < n)
            used += (size_t)snprintf(out + used, n - used, "../");
    const char *rest = target + common + (target[common] == '/');
    snprintf(out + used, n - used, "%s", rest);
}

/* An href: every byte outside the unreserved set and '/' percent-encoded. */
static void put_href(FILE *f, const char *path)
{
    for (const unsigned char *p = (const unsigned char *)path; *p; ++p) {
        if ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') || strchr("-._~/", *p))
            fputc(*p, f);
        else
            fprintf(f, "%%%02X", *p);
    }
}

/* What a job's compare result says, whatever its shape: a string, a boolean, or an object whose
 * "status", "passed" or "ok" gives the verdict, followed by its "message" when it has one (the
 * shape `batch --golden` writes), else by the rest shown compact. "missing" (no golden) is grey:
 * the job's status says whether it failed the job. */
static void put_compare(FILE *f, json_t *c, size_t job)
{
    if (!c) {
        fputs("<td class=\"rem\">&mdash;</td>", f);
        return;
    }
    json_t *verdict = json_is_object(c) ? json_object_get(c, "status") : c;
    if (json_is_object(c) && !verdict)
        verdict = json_object_get(c, "passed") ? json_object_get(c, "passed") : json_object_get(c, "ok");
    const char *word = json_is_string(verdict) ? json_string_value(verdict)
                       : json_is_true(verdict) ? "passed" : json_is_false(verdict) ? "failed" : NULL;
    fprintf(f, "<td class=\"%s\" data-key=\"jobs.%zu.compare.status\">",
            word && (!strcmp(word, "passed") || !strcmp(word, "ok")) ? "ok"
            : word && !strcmp(word, "missing")                      ? "cached"
            : word                                                  ? "failed" : "", job);
    if (word)
        mb_html_escape(f, word);
    const char *message = json_string_value(json_object_get(c, "message"));
    if (message) {
        fputs(" <span class=\"rem\">", f);
        mb_html_escape(f, message);
        fputs("</span>", f);
    } else if (json_is_object(c)) {
        char *text = json_dumps(c, JSON_COMPACT | JSON_PRESERVE_ORDER);
        fputs(" <span class=\"rem\">", f);
        mb_html_escape(f, text);
        fputs("</span>", f);
        free(text);
    }
    fputs("</td>", f);
}

typedef struct index_page {
    json_t *summary;
    char folder[PATH_MAX]; /* index.html's folder, resolved */
} index_page;

static mb_result write_index(FILE *f, void *user, mb_error *err)
{
    (void)err;
    const index_page *p = user;
    json_t *jobs = json_object_get(p->summary, "jobs");
    fputs("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n" MB_HTML_GENERATOR
          "\n<link rel=\"icon\" href=\"data:,\">\n<title>maskbake batch</title>\n<style>"
          "body{font:14px/1.4 system-ui,sans-serif;background:#1d1f21;color:#ddd;padding:16px}"
          "table{border-collapse:collapse}th,td{padding:3px 12px;text-align:left;border-bottom:1px solid #333;"
          "vertical-align:top}td.num{text-align:right}.ok{color:#6c6}.failed{color:#f66}.cached{color:#aaa}"
          ".rem{color:#999}a{color:#8cf}</style></head><body>\n<h1>maskbake batch</h1>\n<p class=\"rem\">", f);
    size_t ok = 0, failed = 0, cached = 0, i;
    json_t *job;
    json_array_foreach(jobs, i, job) {
        const char *s = json_string_value(json_object_get(job, "status"));
        ok += s && !strcmp(s, "ok");
        cached += s && !strcmp(s, "cached");
        failed += !s || !strcmp(s, "failed");
    }
    fprintf(f, "%zu jobs: %zu ok, %zu cached, %zu failed; %.2f s", json_array_size(jobs), ok, cached, failed,
            json_number_value(json_object_get(p->summary, "seconds")));
    if (json_is_true(json_object_get(p->summary, "stopped")))
        fputs("; <span class=\"failed\">stopped by a signal</span>", f);
    fputs("</p>\n<table id=\"jobs\"><tr><th>job</th><th>status</th><th>seconds</th><th>compare</th><th>report</th>"
          "<th>error</th></tr>\n", f);
    json_array_foreach(jobs, i, job) {
        const char *status = json_string_value(json_object_get(job, "status"));
        const char *out = json_string_value(json_object_get(job, "out"));
        fputs("<tr><td>", f);
        mb_html_escape(f, json_string_value(json_object_get(job, "name")));
        fprintf(f, "</td><td class=\"%s\" data-key=\"jobs.%zu.status\">", status ? status : "failed", i);
        mb_html_escape(f, status ? status : "failed");
        fprintf(f, "</td><td class=\"num\" data-key=\"jobs.%zu.seconds\">%.2f</td>", i,
                json_number_value(json_object_get(job, "seconds")));
        put_compare(f, json_object_get(job, "compare"), i);
        fputs("<td>", f);
        char page[PATH_MAX + 16], resolved[PATH_MAX], href[2 * PATH_MAX];
        if (out && snprintf(page, sizeof page, "%s/report.html", out) < (int)sizeof page && realpath(page, resolved)) {
            relative_path(p->folder, resolved, href, sizeof href);
            fputs("<a href=\"", f);
            put_href(f, href);
            fputs("\">report.html</a>", f);
        } else if (out) {
            fputs("<span class=\"rem\">none in ", f);
            mb_html_escape(f, out);
            fputs(" (bake with --report-html)</span>", f);
        }
        fputs("</td><td class=\"rem\">", f);
        mb_html_escape(f, json_string_value(json_object_get(job, "error")));
        fputs("</td></tr>\n", f);
    }
    fputs("</table>\n</body></html>\n", f);
    return MB_OK;
}

mb_result mb_batch_index_write(const char *summary_path, const char *page_path, const char *page_folder,
                               mb_error *err)
{
    json_error_t je;
    index_page p;
    memset(&p, 0, sizeof p);
    mb_result r = MB_OK;
    if (!realpath(page_folder, p.folder))
        r = mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot resolve the folder of its index.html", page_folder);
    if (r == MB_OK && !(p.summary = json_load_file(summary_path, 0, &je)))
        r = mb_error_set(err, MB_ERR_INPUT, "%s: %s", summary_path, je.text);
    if (r == MB_OK)
        r = mb_file_write_atomic(page_path, write_index, &p, err);
    json_decref(p.summary);
    return r;
}
