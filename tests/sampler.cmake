# Tests of the samplers (bake/sampler.c) and adaptive sampling (bake/adaptive.c).
mb_add_unit_test(bake_samplers ${CMAKE_CURRENT_SOURCE_DIR}/bake_samplers.c)
mb_add_unit_test(bake_adaptive ${CMAKE_CURRENT_SOURCE_DIR}/bake_adaptive.c)
mb_add_cli_test(cli_sampler ${CMAKE_CURRENT_SOURCE_DIR}/cli_sampler.sh)
