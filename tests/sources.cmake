# Channel source expressions (pack/source.c, pack/source_images.c).
mb_add_unit_test(pack_source ${CMAKE_CURRENT_SOURCE_DIR}/pack_source.c)
mb_add_cli_test(cli_job ${CMAKE_CURRENT_SOURCE_DIR}/cli_job.sh)
mb_add_cli_test(cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/cli_sources.sh)
mb_add_cli_test(cli_plan ${CMAKE_CURRENT_SOURCE_DIR}/cli_plan.sh)
mb_add_cli_test(cli_derived ${CMAKE_CURRENT_SOURCE_DIR}/cli_derived.sh)
