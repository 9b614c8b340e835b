# The output stage (output/set.c): output sets that commit as one, the record of what maskbake
# owns in a folder, and files created exclusively.
mb_add_unit_test(output_set ${CMAKE_CURRENT_SOURCE_DIR}/output_set.c)
# A bake, a shard and a merge killed at every step of their commit (strace fault injection).
mb_add_cli_test(cli_commit_faults ${CMAKE_CURRENT_SOURCE_DIR}/cli_commit_faults.sh)
set_tests_properties(cli_commit_faults PROPERTIES SKIP_RETURN_CODE 77)
# Symbolic links planted at every path a bake creates are never followed; a narrower rebake.
mb_add_cli_test(cli_no_follow ${CMAKE_CURRENT_SOURCE_DIR}/cli_no_follow.sh)
set_tests_properties(cli_no_follow PROPERTIES SKIP_RETURN_CODE 77)
