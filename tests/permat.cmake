# `maskbake bake --per-material` (cli/cmd_bake.c): one texture set per low-poly material, the
# bits of a --material bake of each, one glTF keeping every material with its own maps.
mb_add_cli_test(cli_permat ${CMAKE_CURRENT_SOURCE_DIR}/cli_permat.sh)
# The shared high-poly scene (mb_high_scene_build, bake/scene.c) under it: the same bits as a scene of its own.
mb_add_unit_test(bake_high_scene ${CMAKE_CURRENT_SOURCE_DIR}/bake_high_scene.c)
# `maskbake bake --udim`: one texture set per UDIM tile (alone or per material and tile), the bits
# of a bake of each tile's part alone, one validated glTF with a material per tile.
mb_add_cli_test(cli_udim ${CMAKE_CURRENT_SOURCE_DIR}/cli_udim.sh)
