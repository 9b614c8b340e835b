# The job stage (job/): a whole bake into a folder through the public job API (maskbake/job.h).
mb_add_unit_test(job_run ${CMAKE_CURRENT_SOURCE_DIR}/job_run.c)
# A --per-material bake of a textured high poly: every set the bits of its material alone.
mb_add_cli_test(cli_permat_textures ${CMAKE_CURRENT_SOURCE_DIR}/cli_permat_textures.sh)
set_tests_properties(cli_permat_textures PROPERTIES SKIP_RETURN_CODE 77)
