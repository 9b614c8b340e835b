# The folders' include rules (DESIGN's layering), and cli/'s use of the public API only, with its
# remaining exceptions listed in tests/layering.sh (a list that only shrinks).
mb_add_cli_test(layering ${CMAKE_CURRENT_SOURCE_DIR}/layering.sh LABEL unit)
