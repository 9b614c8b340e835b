# Replays of the fuzz targets (fuzz/targets.cmake) in the normal build: for each target NAME,
# regression_NAME feeds fuzz/seeds/NAME/ and tests/regressions/NAME/ (every input a fuzzer
# once crashed on) through fuzz/fuzz_NAME.c, which checks the same contract as under
# libFuzzer. fuzz_seeds_replay does the same for the corpus mb_fuzz_seeds generates from the
# fixtures.
include(${CMAKE_SOURCE_DIR}/fuzz/targets.cmake)

add_library(mb_fuzz_replay STATIC ${CMAKE_SOURCE_DIR}/fuzz/fuzz_util.c)
target_include_directories(mb_fuzz_replay PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mb_fuzz_replay PUBLIC libmaskbake)

add_executable(mb_fuzz_seeds ${CMAKE_SOURCE_DIR}/fuzz/make_seeds.c)
target_link_libraries(mb_fuzz_seeds PRIVATE mb_fixtures)

foreach(name ${MB_FUZZ_TARGETS})
  add_executable(replay_${name} ${CMAKE_SOURCE_DIR}/fuzz/fuzz_${name}.c
                 ${CMAKE_SOURCE_DIR}/fuzz/replay_main.c)
  target_link_libraries(replay_${name} PRIVATE mb_fuzz_replay)
  set(inputs "")
  foreach(dir ${CMAKE_SOURCE_DIR}/fuzz/seeds/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    if(IS_DIRECTORY ${dir})
      list(APPEND inputs ${dir})
    endif()
  endforeach()
  if(inputs)
    add_test(NAME regression_${name} COMMAND replay_${name} ${inputs})
    set_tests_properties(regression_${name} PROPERTIES LABELS unit TIMEOUT 120
      ENVIRONMENT "MB_FUZZ_TMP=${CMAKE_BINARY_DIR}/test-tmp")
  endif()
endforeach()

# Every replay_NAME lands in one directory, the one the script is given.
string(JOIN " " MB_FUZZ_TARGET_NAMES ${MB_FUZZ_TARGETS})
add_test(NAME fuzz_seeds_replay COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds_replay.sh)
set_tests_properties(fuzz_seeds_replay PROPERTIES LABELS unit
  ENVIRONMENT "MB_FUZZ_SEEDS=$<TARGET_FILE:mb_fuzz_seeds>;MB_REPLAY_DIR=$<TARGET_FILE_DIR:mb_fuzz_seeds>;MB_FUZZ_TARGET_NAMES=${MB_FUZZ_TARGET_NAMES};MB_TEST_TMP=${CMAKE_BINARY_DIR}/test-tmp;MB_FUZZ_TMP=${CMAKE_BINARY_DIR}/test-tmp;MB_SOURCE_DIR=${CMAKE_SOURCE_DIR}")

# A glTF buffer URI naming a FIFO once blocked the loader forever.
add_test(NAME regression_gltf_fifo COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/regression_gltf_fifo.sh)
set_tests_properties(regression_gltf_fifo PROPERTIES LABELS unit TIMEOUT 60
  ENVIRONMENT "MASKBAKE=$<TARGET_FILE:maskbake>;MB_TEST_TMP=${CMAKE_BINARY_DIR}/test-tmp;MB_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
