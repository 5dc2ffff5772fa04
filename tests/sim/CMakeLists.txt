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
  # The calibration loop: the block laid by the simulator, measured, fitted, a part planned again.
  add_test(NAME sim.calibration_loop
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/calibration_loop_test.sh
                   $<TARGET_FILE:fdm-sim> $<TARGET_FILE:fdmctl>)
  set_tests_properties(sim.calibration_loop PROPERTIES TIMEOUT 120)
endif()

# fdm-sim serve over real ptys: a HostSession on a SerialTransport against the served machine.
add_executable(sim_serve_test serve_link_test.cc serve_settings_test.cc serve_endpoint_test.cc)
target_link_libraries(sim_serve_test PRIVATE fdm_sim_serve fdm_hwlink nlohmann_json::nlohmann_json
                      fmt::fmt fdm_warnings GTest::gtest_main Threads::Threads)
target_include_directories(sim_serve_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
gtest_discover_tests(sim_serve_test TEST_PREFIX "sim.serve." DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 60)

# The fdm-sim serve executable: flags, errors, a run ended by a signal, nothing left behind.
if(TARGET fdm-sim)
  add_executable(sim_serve_command_test serve_command_test.cc)
  target_compile_definitions(sim_serve_command_test PRIVATE FDM_SIM_BIN="$<TARGET_FILE:fdm-sim>")
  target_link_libraries(sim_serve_command_test PRIVATE fdm_hwlink nlohmann_json::nlohmann_json
                        fmt::fmt fdm_warnings GTest::gtest_main Threads::Threads)
  add_dependencies(sim_serve_command_test fdm-sim)
  gtest_discover_tests(sim_serve_command_test TEST_PREFIX "sim.serve." DISCOVERY_TIMEOUT 30
                       PROPERTIES TIMEOUT 60)
endif()
