# fdm_systemd on real sockets, pipes and the environment systemd sets; the unit as systemd reads
# it (systemd-analyze verify and security); cmake --install into a temporary prefix.
add_executable(systemd_test notify_test.cc watchdog_test.cc logger_test.cc)
target_include_directories(systemd_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common
                           ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(systemd_test PRIVATE fdm_systemd fmt::fmt Threads::Threads fdm_warnings
                      GTest::gtest_main)
gtest_discover_tests(systemd_test TEST_PREFIX "systemd.")

find_program(SYSTEMD_ANALYZE systemd-analyze)
find_program(SYSTEMD_SYSUSERS systemd-sysusers)

# The highest exposure `systemd-analyze security --offline=true` may give fdmd.service: just
# above the 1.3 the unit has (docs/SYSTEMD.md), so a hardening line lost fails the test.
set(FDM_UNIT_EXPOSURE_LIMIT 1.4)
add_test(NAME systemd.unit
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/unit_test.sh "${SYSTEMD_ANALYZE}"
                 ${PROJECT_BINARY_DIR}/systemd/fdmd.service ${FDM_UNIT_EXPOSURE_LIMIT}
                 ${PROJECT_SOURCE_DIR}/docs/SYSTEMD.md)
set_tests_properties(systemd.unit PROPERTIES SKIP_RETURN_CODE 77)

# Installs the whole build (fdmd, fdmctl and fdm-sim must be built) into temporary prefixes.
add_test(NAME systemd.install
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_COMMAND}
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${SYSTEMD_ANALYZE}"
                 "${SYSTEMD_SYSUSERS}")
set_tests_properties(systemd.install PROPERTIES TIMEOUT 300)
