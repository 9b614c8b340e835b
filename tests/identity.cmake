# The bake's identity (output/identity.c): every byte a bake reads, its settings and the build
# decide whether a stamp, a batch's cache or a merge may trust earlier results.
mb_add_cli_test(cli_identity ${CMAKE_CURRENT_SOURCE_DIR}/cli_identity.sh)
mb_add_cli_test(cli_merge_trust ${CMAKE_CURRENT_SOURCE_DIR}/cli_merge_trust.sh)
mb_add_unit_test(output_identity ${CMAKE_CURRENT_SOURCE_DIR}/output_identity.c)
