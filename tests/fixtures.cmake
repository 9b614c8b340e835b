# Tests of the procedural fixtures and their generator.
mb_add_unit_test(fixtures_test ${CMAKE_CURRENT_SOURCE_DIR}/fixtures_test.c)
mb_add_cli_test(cli_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/cli_fixtures.sh)
