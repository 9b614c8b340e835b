/* mesh_parts.c - bake groups' part names and matching (mesh/load_obj.c, mesh/parts.c): OBJ o and
 * g lines name parts in order of first use, and mb_parts_match pairs low and high parts by
 * base name (the longest suffix of a side's list cut, case ignored), by explicit pairs first,
 * and names what does not match. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <string.h>

#include "maskbake.h"
#include "tests/test_util.h"

/* One triangle per line of names: "o NAME\nv..\nv..\nv..\nf -3 -2 -1\n" for each. */
static void load_parts(const char *file, const char *keyword, const char *const *names, int count, mb_mesh *m)
{
    char text[4096] = "";
    for (int i = 0; i < count; ++i) {
        size_t used = strlen(text);
        if (names[i])
            used += (size_t)snprintf(text + used, sizeof text - used, "%s %s\n", keyword, names[i]);
        snprintf(text + used, sizeof text - used, "v %d 0 0\nv %d 1 0\nv %d 0 1\nf -3 -2 -1\n", i, i, i);
    }
    mb_error err = {{0}};
    mb_test_check(mb_mesh_load(mb_test_write_text(mb_test_path(file), text), NULL, m, &err), &err);
}

static void test_obj_part_names(void **state)
{
    (void)state;
    const char *names[] = {NULL, "Body_low", "eye  L ", "Body_low"};
    mb_mesh m;
    load_parts("parts_o.obj", "o", names, 4, &m);
    assert_non_null(m.triangle_parts);
    assert_int_equal(m.part_count, 3);
    assert_string_equal(m.parts[0].name, "");     /* faces before the first o */
    assert_string_equal(m.parts[1].name, "Body_low");
    assert_string_equal(m.parts[2].name, "eye  L"); /* the rest of the line, trailing blanks cut */
    const uint32_t want[4] = {0, 1, 2, 1};          /* a name used again is the same part */
    for (int t = 0; t < 4; ++t)
        assert_int_equal(m.triangle_parts[t], want[t]);
    /* A selection keeps each triangle's part and the whole table. */
    mb_mesh sub;
    mb_error err = {{0}};
    mb_test_check(mb_mesh_select_triangles(&m, (const unsigned char[]){0, 0, 1, 1}, &sub, &err), &err);
    assert_int_equal(sub.part_count, 3);
    assert_int_equal(sub.triangle_parts[0], 2);
    assert_int_equal(sub.triangle_parts[1], 1);
    mb_mesh_free(&sub);
    mb_mesh_free(&m);
    /* g lines name parts as o lines do; a file with neither has none. */
    const char *gnames[] = {"A", "B"};
    load_parts("parts_g.obj", "g", gnames, 2, &m);
    assert_int_equal(m.part_count, 2);
    assert_string_equal(m.parts[1].name, "B");
    mb_mesh_free(&m);
    const char *none[] = {NULL, NULL};
    load_parts("parts_none.obj", "o", none, 2, &m);
    assert_null(m.triangle_parts);
    assert_int_equal(m.part_count, 0);
    mb_mesh_free(&m);
}

static void test_match(void **state)
{
    (void)state;
    const char *low_names[] = {"Helmet_low", "visor_LO", "Strap", "helmet_lp"};
    const char *high_names[] = {"HELMET_high", "strap_hp", "Visor_hi", "bolts_high"};
    mb_mesh low, high;
    load_parts("match_low.obj", "o", low_names, 4, &low);
    load_parts("match_high.obj", "o", high_names, 4, &high);
    mb_part_groups g;
    mb_error err = {{0}};
    mb_test_check(mb_parts_match(&low, &high, NULL, &g, &err), &err);
    assert_int_equal(g.group_count, 3); /* helmet (two low parts), visor, strap */
    assert_string_equal(g.names[0].name, "Helmet");
    assert_string_equal(g.names[1].name, "visor");
    assert_string_equal(g.names[2].name, "Strap");
    const uint32_t low_want[4] = {0, 1, 2, 0}, high_want[4] = {0, 2, 1, MB_GROUP_NONE};
    for (int t = 0; t < 4; ++t) {
        assert_int_equal(g.low_triangle_groups[t], low_want[t]);
        assert_int_equal(g.high_triangle_groups[t], high_want[t]);
    }
    assert_int_equal(g.unmatched_high, 1); /* bolts: no low part */
    mb_part_groups_free(&g);

    /* Explicit pairs win over the suffixes; other suffixes can be given. */
    mb_part_match_options mo = {.pairs = "strap=bolts_high", .high_suffixes = "_hp,_hi,_high"};
    mb_test_check(mb_parts_match(&low, &high, &mo, &g, &err), &err);
    assert_int_equal(g.high_triangle_groups[3], g.low_triangle_groups[2]); /* bolts -> the strap's group */
    assert_int_equal(g.high_triangle_groups[1], MB_GROUP_NONE);            /* strap_hp no longer */
    assert_int_equal(g.unmatched_high, 1);
    mb_part_groups_free(&g);

    /* A low part without a high part: MB_ERR_INPUT naming it and the high parts. */
    mo = (mb_part_match_options){.low_suffixes = "_lp"};
    assert_int_equal(mb_parts_match(&low, &high, &mo, &g, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "'Helmet_low', 'visor_LO'"));
    assert_non_null(strstr(err.message, "'HELMET_high'"));
    assert_null(g.names);
    /* Pairs: malformed is a usage error, a missing part an input error naming it. */
    mo = (mb_part_match_options){.pairs = "Helmet_low"};
    assert_int_equal(mb_parts_match(&low, &high, &mo, &g, &err), MB_ERR_USAGE);
    mo = (mb_part_match_options){.pairs = "Helmet_low=nope"};
    assert_int_equal(mb_parts_match(&low, &high, &mo, &g, &err), MB_ERR_INPUT);
    assert_non_null(strstr(err.message, "'nope'"));
    mb_mesh_free(&low);
    mb_mesh_free(&high);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_obj_part_names),
        cmocka_unit_test(test_match),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
