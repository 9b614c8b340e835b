# glTF variants exporters write (required extensions, meshopt, quantization, texture transforms,
# UV sets, materials) and the loader's bad-input contract; meshoptimizer encodes the fixtures.
mb_add_unit_test(mesh_gltf_variants ${CMAKE_CURRENT_SOURCE_DIR}/mesh_gltf_variants.c
  ${CMAKE_CURRENT_SOURCE_DIR}/gltf_synth.c)
target_link_libraries(mesh_gltf_variants PRIVATE meshoptimizer::meshoptimizer)

mb_add_cli_test(cli_gltf_load ${CMAKE_CURRENT_SOURCE_DIR}/cli_gltf_load.sh)

# Schema-breaking glTF that still reads: a warning naming the rule, on the log and in report.json.
mb_add_cli_test(cli_gltf_schema ${CMAKE_CURRENT_SOURCE_DIR}/cli_gltf_schema.sh)
