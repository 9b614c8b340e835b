# The job stage (job/): a whole bake into a folder through the public job API (maskbake/job.h).
mb_add_unit_test(job_run ${CMAKE_CURRENT_SOURCE_DIR}/job_run.c)
