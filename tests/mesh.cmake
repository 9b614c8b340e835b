# Tests of the mesh model, the OpenMesh loaders/writers, mesh analysis and `maskbake info`
#.
mb_add_unit_test(mesh_load ${CMAKE_CURRENT_SOURCE_DIR}/mesh_load.c)
mb_add_unit_test(mesh_analysis ${CMAKE_CURRENT_SOURCE_DIR}/mesh_analysis.c)
mb_add_cli_test(cli_info ${CMAKE_CURRENT_SOURCE_DIR}/cli_info.sh)
mb_add_unit_test(mesh_orientation ${CMAKE_CURRENT_SOURCE_DIR}/mesh_orientation.c)
