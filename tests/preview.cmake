# The preview sheet (pack/preview.c, its canvas in pack/image_oiio.cpp) and `maskbake preview`.
mb_add_unit_test(pack_preview ${CMAKE_CURRENT_SOURCE_DIR}/pack_preview.c)
# preview_probe reads a sheet once and reports on rectangles of it (one process, many checks).
add_executable(preview_probe ${CMAKE_CURRENT_SOURCE_DIR}/preview_probe.c)
target_link_libraries(preview_probe PRIVATE libmaskbake)
mb_add_cli_test(cli_preview ${CMAKE_CURRENT_SOURCE_DIR}/cli_preview.sh)
set_property(TEST cli_preview APPEND PROPERTY ENVIRONMENT "MB_PREVIEW_PROBE=$<TARGET_FILE:preview_probe>")
