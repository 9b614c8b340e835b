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
