# `maskbake batch` in one process: the shared high-poly and scene cache (cli/scene_cache.c) with
# mb_high_scene and cancellation, and the threaded batch's logs, progress ticks, scene key and
# plain bakes' stamps.
mb_add_unit_test(cli_scene_cache ${CMAKE_CURRENT_SOURCE_DIR}/cli_scene_cache.c)
target_link_libraries(cli_scene_cache PRIVATE mb_cli)
mb_add_cli_test(cli_batch_threads ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch_threads.sh)
