# Tests of the bake core and `maskbake bake`.
mb_add_unit_test(bake_ao ${CMAKE_CURRENT_SOURCE_DIR}/bake_ao.c ${CMAKE_CURRENT_SOURCE_DIR}/ao_expect.c)
mb_add_cli_test(cli_bake ${CMAKE_CURRENT_SOURCE_DIR}/cli_bake.sh)
mb_add_unit_test(bake_sampler ${CMAKE_CURRENT_SOURCE_DIR}/bake_sampler.c)
mb_add_cli_test(cli_bake_channels ${CMAKE_CURRENT_SOURCE_DIR}/cli_bake_channels.sh)
# The high poly's triangles paired into Embree quads (bake/quads.c) and their hits mapped back.
mb_add_unit_test(bake_quads ${CMAKE_CURRENT_SOURCE_DIR}/bake_quads.c)
# The texel-space denoiser (bake/denoise.c) and UV islands (mesh/uv_islands.c).
mb_add_unit_test(bake_denoise ${CMAKE_CURRENT_SOURCE_DIR}/bake_denoise.c)
