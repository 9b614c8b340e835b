/* report_html.h - the page writers' shared pieces (report/report_html.c, report/batch_index.c);
 * the pages themselves are public API (maskbake/report.h). */
#ifndef MB_REPORT_REPORT_HTML_H
#define MB_REPORT_REPORT_HTML_H

#include "maskbake/report.h"

#include <stdio.h>

/* The generator meta tag every page starts with; mb_html_is_maskbake_page looks for it. */
#define MB_HTML_GENERATOR "<meta name=\"generator\" content=\"maskbake\">"

/* Appends text to f with the five HTML specials escaped. */
void mb_html_escape(FILE *f, const char *text);

/* Writes f to path's temporary name and renames it into place; the shared end of the page
 * writers. write fills the stream; MB_ERR_OUTPUT names path when any step fails. */
mb_result mb_html_write_atomic(const char *path, mb_result (*write)(FILE *f, void *user, mb_error *err),
                               void *user, mb_error *err);

#endif
