# The overwrite guard of `maskbake bake` (cli/output_guard.c): inputs and the files they
# reference are never written over; files no earlier bake wrote need --force.
mb_add_cli_test(cli_guard ${CMAKE_CURRENT_SOURCE_DIR}/cli_guard.sh)
