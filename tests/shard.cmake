# Sharded bakes: parts merged and padded give the unsharded bits (library and CLI), and the
# distribution recipes (GNU parallel with local slots, the Slurm script's dry run).
mb_add_unit_test(bake_shard ${CMAKE_CURRENT_SOURCE_DIR}/bake_shard.c)
# The parts written, read back and merged in a job through maskbake/shard.h alone (job/shard.c).
mb_add_unit_test(job_shard ${CMAKE_CURRENT_SOURCE_DIR}/job_shard.c)
mb_add_cli_test(cli_shard ${CMAKE_CURRENT_SOURCE_DIR}/cli_shard.sh)
