# `maskbake batch` (cli/cmd_batch.c): manifests, parallel jobs, stamps, JUnit, --shard-jobs, SIGTERM.
mb_add_cli_test(cli_batch ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch.sh)
# The manifest checked whole before any job runs: output folders apart, golden names unique.
mb_add_cli_test(cli_batch_manifest ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch_manifest.sh)
# A user's bake.log untouched; SIGPIPE on stdout or stderr stops a bake or batch as SIGTERM does.
mb_add_cli_test(cli_batch_errors ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch_errors.sh)
# Each job's error kept in batch.json when its output disk is full (a small tmpfs).
mb_add_cli_test(cli_batch_fullfs ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch_fullfs.sh)
set_tests_properties(cli_batch_fullfs PROPERTIES SKIP_RETURN_CODE 77)
