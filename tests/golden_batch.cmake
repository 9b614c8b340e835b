# `maskbake batch --golden DIR` (cli/cmd_batch.c over mb_compare_paths in pack/compare.c):
# regression bakes against golden folders made by an earlier batch run.
mb_add_cli_test(cli_batch_golden ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch_golden.sh)
