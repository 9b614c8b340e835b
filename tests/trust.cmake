# Inputs that leave nothing to bake (no UV area, no texel covered) and JSON nested past the
# readers' limit: each a one-line failure, never an empty result or a crash.
mb_add_cli_test(cli_empty_bake ${CMAKE_CURRENT_SOURCE_DIR}/cli_empty_bake.sh)
mb_add_cli_test(cli_json_depth ${CMAKE_CURRENT_SOURCE_DIR}/cli_json_depth.sh)
# maskbake preview / report redraw a bake folder's sheet and page through its output set.
mb_add_cli_test(cli_views_owned ${CMAKE_CURRENT_SOURCE_DIR}/cli_views_owned.sh)
# batch.json, index.html and the JUnit file go through their folder's output set.
mb_add_cli_test(cli_batch_owned ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch_owned.sh)
# The build's part of the identity: what of the binary and the OpenImageIO module runs.
mb_add_cli_test(cli_build_identity ${CMAKE_CURRENT_SOURCE_DIR}/cli_build_identity.sh)
