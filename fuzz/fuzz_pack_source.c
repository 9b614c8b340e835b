/* fuzz_pack_source.c - mb_source_parse (channel sources: `maskbake pack --r ...`, the bake's
 * channel flags and job files) on the input up to its first NUL, in the three modes the
 * callers use (pack's no signals, a smoothness channel, any other channel). Checks the rules of
 * maskbake.h: success or MB_ERR_USAGE with a one-line message and a column inside the text,
 * the result zeroed on failure; on success the nodes are in evaluation order with valid
 * operands, constants and the result lie in [0, 1], the signal set is exactly the signals
 * read (none for pack, normal-variance never on a smoothness channel), and a copy evaluates
 * to the same row. */
#define _POSIX_C_SOURCE 200809L
#include "fuzz/fuzz_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void check_parsed(const mb_source_expr *e, const char *text, const mb_source_parse_options *o)
{
    MB_FUZZ_REQUIRE(e->node_count >= 1 && e->nodes, "a parsed source has no node");
    MB_FUZZ_REQUIRE(e->text && !strcmp(e->text, text), "the source's text is not the input");
    mb_signal_set read = 0;
    for (int i = 0; i < e->node_count; ++i) {
        const mb_source_node *n = &e->nodes[i];
        switch (n->op) {
        case MB_SRC_CONSTANT:
            MB_FUZZ_REQUIRE(n->value >= 0.0f && n->value <= 1.0f, "a constant outside [0, 1]");
            break;
        case MB_SRC_SIGNAL:
            MB_FUZZ_REQUIRE((unsigned)n->signal < MB_SIG_COUNT, "a signal out of range");
            read |= MB_SIGNAL_BIT(n->signal);
            break;
        case MB_SRC_IMAGE:
            MB_FUZZ_REQUIRE(n->image >= 0 && n->image < e->image_count, "an image index out of range");
            break;
        case MB_SRC_MIN:
        case MB_SRC_MAX:
        case MB_SRC_MUL:
            MB_FUZZ_REQUIRE(n->args[1] >= 0 && n->args[1] < i, "a second operand after its operation");
            /* fall through */
        case MB_SRC_INVERT:
        case MB_SRC_REMAP:
        case MB_SRC_SMOOTHSTEP:
        case MB_SRC_GAMMA:
            MB_FUZZ_REQUIRE(n->args[0] >= 0 && n->args[0] < i, "an operand after its operation");
            break;
        default:
            MB_FUZZ_REQUIRE(0, "an unknown operation");
        }
        if (n->op == MB_SRC_REMAP || n->op == MB_SRC_SMOOTHSTEP)
            MB_FUZZ_REQUIRE(isfinite(n->params[0]) && isfinite(n->params[1]) && n->params[0] != n->params[1],
                            "remap or smoothstep bounds that are equal or not finite");
        if (n->op == MB_SRC_GAMMA)
            MB_FUZZ_REQUIRE(n->params[0] > 0.0f && isfinite(n->params[0]), "a gamma that is not > 0");
    }
    MB_FUZZ_REQUIRE(read == e->signals, "the signal set is not the signals read");
    if (o->no_signals)
        MB_FUZZ_REQUIRE(e->signals == 0, "pack's source reads a signal");
    if (o->smoothness)
        MB_FUZZ_REQUIRE(!(e->signals & MB_SIGNAL_BIT(MB_SIG_NORMAL_VARIANCE)),
                        "normal-variance on a smoothness channel is not the filtered smoothness");
    for (int i = 0; i < e->image_count; ++i) {
        MB_FUZZ_REQUIRE(e->images[i].path && e->images[i].path[0], "an empty image path");
        MB_FUZZ_REQUIRE(e->images[i].channel >= -1 && e->images[i].channel <= 3, "a channel outside -1..3");
    }
    float v;
    if (mb_source_is_constant(e, &v))
        MB_FUZZ_REQUIRE(e->signals == 0 && e->image_count == 0 && v >= 0.0f && v <= 1.0f,
                        "a constant source that reads something");

    /* Evaluated over neutral signals and missing images: finite, in [0, 1], and a copy agrees. */
    enum { W = 3 };
    mb_source_inputs in;
    memset(&in, 0, sizeof in);
    in.width = W;
    in.height = 1;
    float *scratch = malloc(mb_source_scratch_floats(e, W) * sizeof *scratch);
    mb_source_expr copy;
    mb_error err = {{0}};
    if (!scratch || mb_source_copy(e, &copy, &err) != MB_OK) {
        free(scratch);
        return;
    }
    float row[W], again[W];
    mb_source_eval_row(e, &in, 0, row, scratch);
    mb_source_eval_row(&copy, &in, 0, again, scratch);
    for (int x = 0; x < W; ++x) {
        MB_FUZZ_REQUIRE(row[x] >= 0.0f && row[x] <= 1.0f, "an evaluated value outside [0, 1]");
        MB_FUZZ_REQUIRE(row[x] == again[x], "a copy evaluates differently");
    }
    mb_source_free(&copy);
    free(scratch);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = 0;
    const size_t len = strlen(text);
    static const mb_source_parse_options modes[3] = {{0, 1, NULL}, {1, 0, NULL}, {0, 0, "base"}};
    for (int m = 0; m < 3; ++m) {
        mb_source_expr e;
        mb_error err = {{0}};
        int column = -1;
        mb_result r = mb_source_parse(text, &modes[m], &e, &column, &err);
        if (r == MB_OK) {
            MB_FUZZ_REQUIRE(column == 0, "a parsed source reports an error column");
            check_parsed(&e, text, &modes[m]);
            mb_source_free(&e);
        } else {
            MB_FUZZ_REQUIRE(r == MB_ERR_USAGE || r == MB_ERR_NOMEM, "mb_source_parse failed with another code");
            mb_fuzz_check_error(&err, NULL);
            MB_FUZZ_REQUIRE(e.node_count == 0 && !e.nodes && !e.text, "a rejected source is not zeroed");
            if (r == MB_ERR_USAGE && len <= 65536)
                MB_FUZZ_REQUIRE(column >= 1 && (size_t)column <= len + 1, "an error column outside the text");
        }
    }
    free(text);
    return 0;
}
