# The row-wise adaptive AO trace against the texel-by-texel one (bake/adaptive.c).
mb_add_unit_test(bake_adaptive_rows ${CMAKE_CURRENT_SOURCE_DIR}/bake_adaptive_rows.c)
