# OpenImageIO loaded on first use (pack/image_module.c): which commands map it, the errors of a
# missing, broken or foreign module, where it is looked for, and a one-time load under threads.
add_library(lazy_wrong_abi MODULE ${CMAKE_CURRENT_SOURCE_DIR}/lazy_wrong_abi.c)
target_include_directories(lazy_wrong_abi PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/include)
mb_add_cli_test(cli_lazy ${CMAKE_CURRENT_SOURCE_DIR}/cli_lazy.sh)
set_property(TEST cli_lazy APPEND PROPERTY ENVIRONMENT
  "MB_WRONG_ABI_MODULE=$<TARGET_FILE:lazy_wrong_abi>;MB_BUILD_DIR=${CMAKE_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND}")

mb_add_unit_test(lazy_load ${CMAKE_CURRENT_SOURCE_DIR}/lazy_load.c)
target_link_libraries(lazy_load PRIVATE Threads::Threads)
# The same binary without a module: every image call fails naming the file, nothing crashes.
add_test(NAME lazy_load_unloadable COMMAND lazy_load)
set_tests_properties(lazy_load_unloadable PROPERTIES LABELS unit ENVIRONMENT
  "MB_TEST_TMP=${CMAKE_BINARY_DIR}/test-tmp;MB_SOURCE_DIR=${CMAKE_SOURCE_DIR};MB_EXPECT_UNLOADABLE=1;MASKBAKE_OIIO_MODULE=${CMAKE_BINARY_DIR}/test-tmp/no-such-module.so;MB_OIIO_MODULE_REAL=$<TARGET_FILE:maskbake-oiio>")
