# The machine program file (hwlink), and the pipeline: roads to program commands, build-time
# estimate, G-code, the job with progress and cancellation, and the demo builds.
add_executable(program_file_test program_file_test.cc)
target_link_libraries(program_file_test PRIVATE fdm_hwlink_protocol fdm_warnings GTest::gtest_main)
target_compile_definitions(program_file_test PRIVATE FDM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(program_file_test TEST_PREFIX "pipeline.")

if(NOT TARGET fdm_calibdb)
  return()  # the pipeline tests take their flow model from the calibration database
endif()
add_executable(pipeline_test program_test.cc job_test.cc demo_builds_test.cc local_split_test.cc)
target_link_libraries(pipeline_test PRIVATE fdm_pipeline fdm_calibdb fdm_meshgen fdm_warnings
                      GTest::gtest_main)
target_compile_definitions(pipeline_test PRIVATE FDM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(pipeline_test TEST_PREFIX "pipeline.")

if(TARGET fdmctl)
  add_test(NAME fdmctl_plan
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fdmctl_plan_test.sh $<TARGET_FILE:fdmctl>)
endif()

# Local-split against local slicing on the simulator (the simulator does not link the pipeline).
if(TARGET fdm_sim)
  add_executable(pipeline_sim_test local_split_sim_test.cc)
  target_link_libraries(pipeline_sim_test PRIVATE fdm_pipeline fdm_calibdb fdm_sim fdm_meshgen
                        fdm_warnings GTest::gtest_main)
  gtest_discover_tests(pipeline_sim_test TEST_PREFIX "pipeline." DISCOVERY_TIMEOUT 60)
endif()
