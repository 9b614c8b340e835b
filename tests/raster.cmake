# Tests of the UV rasterizer and the padding.
mb_add_unit_test(bake_raster ${CMAKE_CURRENT_SOURCE_DIR}/bake_raster.c)
mb_add_unit_test(bake_dilate ${CMAKE_CURRENT_SOURCE_DIR}/bake_dilate.c)
