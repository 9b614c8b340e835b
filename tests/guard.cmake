# The overwrite guard of `maskbake bake` (output/guard.c): inputs and the files they
# reference are never written over; files no earlier bake wrote need --force.
mb_add_cli_test(cli_guard ${CMAKE_CURRENT_SOURCE_DIR}/cli_guard.sh)
# The record of hashes the guard fills as it reads, which the stamp then reads from.
mb_add_unit_test(cli_file_digest ${CMAKE_CURRENT_SOURCE_DIR}/cli_file_digest.c)
target_link_libraries(cli_file_digest PRIVATE mb_cli)
