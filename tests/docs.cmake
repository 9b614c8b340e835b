# The shell examples of README.md and docs/*.md (fenced ```sh blocks), run on generated fixtures.
mb_add_cli_test(docs_examples ${CMAKE_CURRENT_SOURCE_DIR}/docs_examples.sh)
set_tests_properties(docs_examples PROPERTIES TIMEOUT 300)
