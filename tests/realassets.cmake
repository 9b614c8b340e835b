# Real assets bake right with the defaults (cli/, mesh/, pack/ preview, report/).
# --per-material with 19 materials and --preview / --report-html: no fixed image limit loses the bake.
mb_add_cli_test(cli_many_materials ${CMAKE_CURRENT_SOURCE_DIR}/cli_many_materials.sh)
