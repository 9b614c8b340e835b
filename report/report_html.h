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

#endif
