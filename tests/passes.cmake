# Tests of the pass graph (plan, counters) and of each derived signal against exact answers.
mb_add_unit_test(bake_plan ${CMAKE_CURRENT_SOURCE_DIR}/bake_plan.c)
mb_add_unit_test(bake_passes ${CMAKE_CURRENT_SOURCE_DIR}/bake_passes.c)
mb_add_cli_test(cli_passes ${CMAKE_CURRENT_SOURCE_DIR}/cli_passes.sh)
mb_add_unit_test(bake_footprint ${CMAKE_CURRENT_SOURCE_DIR}/bake_footprint.c)
mb_add_cli_test(cli_denoise ${CMAKE_CURRENT_SOURCE_DIR}/cli_denoise.sh)
mb_add_unit_test(bake_signals ${CMAKE_CURRENT_SOURCE_DIR}/bake_signals.c)
mb_add_cli_test(cli_signals ${CMAKE_CURRENT_SOURCE_DIR}/cli_signals.sh)
