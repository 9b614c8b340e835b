# Every [default] of `maskbake bake --help` (and plan's, preview's, report's, pack's, info's) is
# what the program resolves when the option is not given; maskbake.h and docs/bake.md agree.
mb_add_cli_test(cli_defaults ${CMAKE_CURRENT_SOURCE_DIR}/cli_defaults.sh)
set_tests_properties(cli_defaults PROPERTIES TIMEOUT 300)
