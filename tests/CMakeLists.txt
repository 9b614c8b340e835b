# Each stage's tests live in their own fragment (tests/<stage>.cmake), mirroring the folders.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

set(MB_TEST_UTIL_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/test_util.c)

# mb_add_unit_test(NAME SOURCES... ) : a cmocka test binary labelled `unit`, linked with the
# shared scaffolding tests/test_util.c (scratch directory, file helpers).
function(mb_add_unit_test name)
  add_executable(${name} ${ARGN} ${MB_TEST_UTIL_SOURCE})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE libmaskbake mb_fixtures PkgConfig::CMOCKA)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS unit SKIP_RETURN_CODE 77
    ENVIRONMENT "MB_TEST_TMP=${CMAKE_BINARY_DIR}/test-tmp;MB_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endfunction()

# mb_add_cli_test(NAME SCRIPT [LABEL label]) : a shell script that drives the real CLI. Exit 77
# is a skip: a check that could not run says what it could not run and exits 77, never 0.
function(mb_add_cli_test name script)
  cmake_parse_arguments(T "" "LABEL" "" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL integration)
  endif()
  add_test(NAME ${name} COMMAND bash ${script})
  set_tests_properties(${name} PROPERTIES LABELS ${T_LABEL} SKIP_RETURN_CODE 77
    ENVIRONMENT "MASKBAKE=$<TARGET_FILE:maskbake>;MB_FIXTURES_BIN=$<TARGET_FILE:maskbake-fixtures>;MB_TEST_TMP=${CMAKE_BINARY_DIR}/test-tmp;MB_SOURCE_DIR=${CMAKE_SOURCE_DIR};MB_REPORT_3D=${MB_REPORT_3D_BUILT}")
endfunction()

file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-tmp)
file(GLOB MB_TEST_FRAGMENTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(fragment ${MB_TEST_FRAGMENTS})
  include(${fragment})
endforeach()
