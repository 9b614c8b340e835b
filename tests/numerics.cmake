# Hard cases stay numerically stable (issue 9) and UVs outside [0, 1] (issue 13): scale-free
# offsets, back faces, cage checks, hostile fixtures, the UV tile rule; and their CLI side.
mb_add_unit_test(bake_numerics ${CMAKE_CURRENT_SOURCE_DIR}/bake_numerics.c ${CMAKE_CURRENT_SOURCE_DIR}/ao_expect.c)
mb_add_cli_test(cli_numerics ${CMAKE_CURRENT_SOURCE_DIR}/cli_numerics.sh)
