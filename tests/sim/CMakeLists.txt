# The simulator: machine (motion, material, faults), deposit, G-code reader, replay and verify.
add_executable(sim_test machine_test.cc)
target_link_libraries(sim_test PRIVATE fdm_sim fdm_warnings GTest::gtest_main)
gtest_discover_tests(sim_test TEST_PREFIX "sim.")

# fdm-sim serve over real ptys: a HostSession on a SerialTransport against the served machine.
find_package(nlohmann_json REQUIRED)
add_executable(sim_serve_test serve_link_test.cc serve_settings_test.cc)
target_link_libraries(sim_serve_test PRIVATE fdm_sim_serve fdm_hwlink nlohmann_json::nlohmann_json
                      fmt::fmt fdm_warnings GTest::gtest_main Threads::Threads)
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
