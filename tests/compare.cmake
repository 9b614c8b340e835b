# `maskbake compare` (mb_image_compare in pack/image_oiio.cpp, mb_compare_paths in
# pack/compare.c, cli/cmd_compare.c) and the
# golden bakes of fixtures/golden/ it checks.
mb_add_unit_test(pack_compare ${CMAKE_CURRENT_SOURCE_DIR}/pack_compare.c)
# Two folders compared through maskbake/compare.h alone (pack/compare.c).
mb_add_unit_test(compare_paths ${CMAKE_CURRENT_SOURCE_DIR}/compare_paths.c)
mb_add_cli_test(cli_compare ${CMAKE_CURRENT_SOURCE_DIR}/cli_compare.sh)
mb_add_cli_test(cli_golden ${CMAKE_CURRENT_SOURCE_DIR}/cli_golden.sh)
