# Bake groups matched by name (mesh/parts.c, bake/groups.c, cli/bake_groups.c): two
# interpenetrating parts bake without bleeding, each part's texels the bits of its own bake
# (--ao-scope group), the other part occluding under --ao-scope all; OBJ o/g and glTF node names;
# unmatched names exit 3 naming them; the same bits for 1 and 2 threads.
mb_add_cli_test(cli_groups ${CMAKE_CURRENT_SOURCE_DIR}/cli_groups.sh)
# OBJ o/g part names in order of first use, and mb_parts_match's rules and errors.
mb_add_unit_test(mesh_parts ${CMAKE_CURRENT_SOURCE_DIR}/mesh_parts.c)
# Bake groups from one file a part: --low/--high naming folders (mesh/load_folder.c) bake the
# bits of one OBJ with o lines; --skip-unchanged sees every part file; bad folders exit 3.
mb_add_cli_test(cli_part_folder ${CMAKE_CURRENT_SOURCE_DIR}/cli_part_folder.sh)
