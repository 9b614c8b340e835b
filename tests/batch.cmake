# `maskbake batch` (cli/cmd_batch.c): manifests, parallel jobs, stamps, JUnit, --shard-jobs, SIGTERM.
mb_add_cli_test(cli_batch ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch.sh)
# The manifest checked whole before any job runs: output folders apart, golden names unique.
mb_add_cli_test(cli_batch_manifest ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch_manifest.sh)
