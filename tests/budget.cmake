# Memory budget (issues 9 and 10): a bake that cannot fit is refused before it allocates, with
# the memory it would need; and the CLI's size errors.
mb_add_unit_test(bake_budget ${CMAKE_CURRENT_SOURCE_DIR}/bake_budget.c)
mb_add_cli_test(cli_budget ${CMAKE_CURRENT_SOURCE_DIR}/cli_budget.sh)
