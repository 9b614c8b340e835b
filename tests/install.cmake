# The installed package (libmaskbake.so, maskbake.h, CMake package, pkg-config) and
# docs/examples/bake.c built against it in a temporary prefix.
mb_add_cli_test(install_package ${CMAKE_CURRENT_SOURCE_DIR}/install_package.sh)
set_property(TEST install_package APPEND PROPERTY ENVIRONMENT
  "MB_BUILD_DIR=${CMAKE_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND}")
set_tests_properties(install_package PROPERTIES TIMEOUT 300)
# The Python module (python/) installed by pip into a venv over the installed library.
mb_add_cli_test(python_bindings ${CMAKE_CURRENT_SOURCE_DIR}/python_bindings.sh)
set_property(TEST python_bindings APPEND PROPERTY ENVIRONMENT
  "MB_BUILD_DIR=${CMAKE_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND}")
set_tests_properties(python_bindings PROPERTIES TIMEOUT 300)
