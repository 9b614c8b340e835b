/* Result codes and error messages shared by every stage. */
#include "maskbake.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

mb_result mb_error_set(mb_error *err, mb_result code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
        /* The contract is one line: a newline from a library message would break log parsers. */
        for (char *p = err->message; *p; ++p)
            if (*p == '\n' || *p == '\r')
                *p = ' ';
    }
    return code;
}

int mb_result_exit_code(mb_result r)
{
    switch (r) {
    case MB_OK: return 0;
    case MB_ERR_USAGE: return 2;
    case MB_ERR_INPUT: return 3;
    case MB_ERR_OUTPUT: return 4;
    case MB_ERR_FAILED:
    case MB_ERR_NOMEM:
    default: return 1;
    }
}

const char *mb_result_string(mb_result r)
{
    switch (r) {
    case MB_OK: return "ok";
    case MB_ERR_FAILED: return "failed";
    case MB_ERR_USAGE: return "usage error";
    case MB_ERR_INPUT: return "invalid input";
    case MB_ERR_OUTPUT: return "output error";
    case MB_ERR_NOMEM: return "out of memory";
    }
    return "unknown";
}
