# Slow checks, run with `ctest -L slow`. The default suite skips them.

# An LD_PRELOAD shim that lets Valgrind 3.19 get past libhwy's RDTSCP (see the source).
add_library(mb_valgrind_hwy_shim MODULE ${CMAKE_CURRENT_SOURCE_DIR}/valgrind_hwy_shim.c)

# One end-to-end `maskbake bake` under Valgrind memcheck: fails on any invalid read/write, use of
# uninitialised memory or leak (exit 77 = skipped when valgrind is missing or the build is
# sanitized: Valgrind and ASan cannot share a process).
mb_add_cli_test(slow_valgrind_bake ${CMAKE_CURRENT_SOURCE_DIR}/slow_valgrind_bake.sh LABEL slow)
set_property(TEST slow_valgrind_bake APPEND PROPERTY ENVIRONMENT
  "MB_VALGRIND_SHIM=$<TARGET_FILE:mb_valgrind_hwy_shim>")
set_tests_properties(slow_valgrind_bake PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
