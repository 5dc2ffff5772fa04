# The simulator: machine (motion, material, faults), deposit, G-code reader, replay and verify.
add_executable(sim_test machine_test.cc)
target_link_libraries(sim_test PRIVATE fdm_sim fdm_warnings GTest::gtest_main)
gtest_discover_tests(sim_test TEST_PREFIX "sim.")
