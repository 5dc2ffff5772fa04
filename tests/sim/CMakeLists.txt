# The simulator: machine (motion, material, faults), deposit, G-code reader, replay and verify.
find_package(nlohmann_json REQUIRED)
add_executable(sim_test machine_test.cc deposit_test.cc gcode_test.cc config_test.cc)
target_link_libraries(sim_test PRIVATE fdm_sim fdm_meshgen nlohmann_json::nlohmann_json fdm_warnings
                      GTest::gtest_main)
gtest_discover_tests(sim_test TEST_PREFIX "sim.")

# Builds planned by the pipeline and replayed (the simulator itself does not link the pipeline).
if(TARGET fdm_calibdb AND TARGET fdm_pipeline)
  add_executable(sim_build_test build_test.cc)
  target_link_libraries(sim_build_test PRIVATE fdm_sim fdm_pipeline fdm_calibdb fdm_meshgen
                        fdm_warnings GTest::gtest_main)
  gtest_discover_tests(sim_build_test TEST_PREFIX "sim." DISCOVERY_TIMEOUT 60)
endif()

if(TARGET fdm-sim AND TARGET fdmctl)
  add_test(NAME sim.fdm_sim_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fdm_sim_cli_test.sh $<TARGET_FILE:fdm-sim>
                   $<TARGET_FILE:fdmctl>)
endif()
