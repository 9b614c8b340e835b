# Tests of image I/O, layouts and `maskbake pack`.
mb_add_unit_test(pack_image ${CMAKE_CURRENT_SOURCE_DIR}/pack_image.c)
mb_add_unit_test(pack_layout ${CMAKE_CURRENT_SOURCE_DIR}/pack_layout.c)
mb_add_unit_test(pack_pack ${CMAKE_CURRENT_SOURCE_DIR}/pack_pack.c)
mb_add_cli_test(cli_pack ${CMAKE_CURRENT_SOURCE_DIR}/cli_pack.sh)
