# glTF through tinygltf: loading (mesh/gltf_tinygltf.cpp), tangents (mesh/tangents.c) and the
# engine-ready export (pack/gltf_export.c), checked by hand-written files and by the Khronos
# validator (scripts/validate_gltf.mjs; skipped with code 77 when it is not installed).
mb_add_unit_test(mesh_gltf ${CMAKE_CURRENT_SOURCE_DIR}/mesh_gltf.c ${CMAKE_CURRENT_SOURCE_DIR}/gltf_synth.c)
mb_add_unit_test(pack_gltf ${CMAKE_CURRENT_SOURCE_DIR}/pack_gltf.c)

add_executable(mb_test_gltf_export ${CMAKE_CURRENT_SOURCE_DIR}/gltf_export_tool.c)
target_link_libraries(mb_test_gltf_export PRIVATE libmaskbake)

mb_add_cli_test(pack_gltf_validate ${CMAKE_CURRENT_SOURCE_DIR}/pack_gltf_validate.sh)
set_property(TEST pack_gltf_validate APPEND PROPERTY ENVIRONMENT
  "MB_GLTF_EXPORT_TOOL=$<TARGET_FILE:mb_test_gltf_export>")
set_tests_properties(pack_gltf_validate PROPERTIES SKIP_RETURN_CODE 77)
