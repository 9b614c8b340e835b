# Edge shapes through the real CLI (odd sizes, tiles, threads, NaN/Inf image inputs): also the
# paths scripts/sanitize.sh (ASan + UBSan) checks. The Valgrind test is in tests/slow.cmake.
mb_add_cli_test(cli_edge_shapes ${CMAKE_CURRENT_SOURCE_DIR}/cli_edge_shapes.sh)
