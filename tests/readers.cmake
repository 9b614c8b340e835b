# The OBJ, PLY, OFF and STL readers (mesh/load_*.c): format variants on generated files.
mb_add_unit_test(mesh_readers ${CMAKE_CURRENT_SOURCE_DIR}/mesh_readers.c)
