# Real assets bake right with the defaults (cli/, mesh/, pack/ preview, report/).
# --per-material with 19 materials and --preview / --report-html: no fixed image limit loses the bake.
mb_add_cli_test(cli_many_materials ${CMAKE_CURRENT_SOURCE_DIR}/cli_many_materials.sh)
# Inputs as real exports give them: up axes, ZBrush polypaint, text encodings.
mb_add_cli_test(cli_real_inputs ${CMAKE_CURRENT_SOURCE_DIR}/cli_real_inputs.sh)
# OBJ as real tools write it: ZBrush polypaint as vertex colour, byte-order marks, UTF-16 named.
mb_add_unit_test(mesh_real_exports ${CMAKE_CURRENT_SOURCE_DIR}/mesh_real_exports.c)
# A layered high poly (outer shell over an enclosed part, a floating panel, a reversed copy)
# baked with the defaults: no black texels, the analytic AO, the layering warning for nearest.
mb_add_cli_test(cli_layered ${CMAKE_CURRENT_SOURCE_DIR}/cli_layered.sh)
# The real-asset suite: stand-ins of layered models (tests/real_asset_standins.py) and assimp's
# Wuson, baked with the defaults, against stored references (fixtures/real_assets).
mb_add_cli_test(cli_real_assets ${CMAKE_CURRENT_SOURCE_DIR}/cli_real_assets.sh)
# OBJ, PLY, OFF and STL that say what the readers read past (free-form geometry, a missing
# mtllib, an undefined usemtl, STL normals against the winding, face colours): one warning a rule.
mb_add_cli_test(cli_mesh_warnings ${CMAKE_CURRENT_SOURCE_DIR}/cli_mesh_warnings.sh)
# Blender's cage bake against the defaults on the suite's models (bench/blender_real_assets.sh
# --check: agreement where no rule differs by design); labelled slow and blender, skipped (77)
# without Blender; about 2 minutes on 2 cores, at most 30.
add_test(NAME blender_real_assets COMMAND bash ${CMAKE_SOURCE_DIR}/bench/blender_real_assets.sh --no-build --check
         --out ${CMAKE_BINARY_DIR}/test-tmp/blender-real-assets)
set_tests_properties(blender_real_assets PROPERTIES LABELS "slow;blender" SKIP_RETURN_CODE 77 TIMEOUT 1800
  ENVIRONMENT "MB_BUILD_DIR=${CMAKE_BINARY_DIR};MB_BLENDER_TIMEOUT=600")
