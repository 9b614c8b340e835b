# Regression tests for the findings of the code review.
mb_add_cli_test(cli_review ${CMAKE_CURRENT_SOURCE_DIR}/cli_review.sh)
