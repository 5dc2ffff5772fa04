# fdmd as a systemd service: the unit, the system user, the udev rule for serial adapters, the
# kernel modules the unit's device list needs, and the example configuration, with their
# `cmake --install` rules. Relative directories are under the install prefix.
set(FDM_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING "Where fdmd.service is installed")
set(FDM_UDEV_RULES_DIR "lib/udev/rules.d" CACHE STRING "Where 60-fdm-serial.rules is installed")
set(FDM_SYSUSERS_DIR "lib/sysusers.d" CACHE STRING "Where the fdmd user's sysusers.d file goes")
set(FDM_MODULES_LOAD_DIR "lib/modules-load.d" CACHE STRING
    "Where the modules-load.d file for the serial drivers goes")

# The unit names the installed fdmd, so cmake --install writes it (configure_unit.cmake) once
# the prefix is known: `cmake --install --prefix` may set another than the one configured.
set(unit_in ${CMAKE_CURRENT_SOURCE_DIR}/fdmd.service.in)
set(unit_out ${CMAKE_CURRENT_BINARY_DIR}/install/fdmd.service)
install(CODE "
  set(FDM_UNIT_IN [[${unit_in}]])
  set(FDM_UNIT_OUT [[${unit_out}]])
  set(FDM_BINDIR [[${CMAKE_INSTALL_BINDIR}]])
  set(FDM_DOCDIR [[${CMAKE_INSTALL_DOCDIR}]])
  include([[${CMAKE_CURRENT_SOURCE_DIR}/configure_unit.cmake]])")
install(FILES ${unit_out} DESTINATION ${FDM_SYSTEMD_UNIT_DIR})
install(FILES fdmd.sysusers DESTINATION ${FDM_SYSUSERS_DIR} RENAME fdmd.conf)
install(FILES fdmd.modules-load DESTINATION ${FDM_MODULES_LOAD_DIR} RENAME fdmd.conf)
install(FILES 60-fdm-serial.rules DESTINATION ${FDM_UDEV_RULES_DIR})
# Only the example: a real /etc/fdmd/fdmd.conf is the administrator's and never touched.
install(FILES fdmd.conf.example DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/fdmd)
install(FILES ${PROJECT_SOURCE_DIR}/docs/SYSTEMD.md ${PROJECT_SOURCE_DIR}/docs/CONFIG.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The same unit for the build tree, naming the fdmd just built, for the tests
# (tests/systemd: systemd-analyze verify and security).
set(FDM_FULL_BINDIR ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set(FDM_FULL_DOCDIR ${PROJECT_SOURCE_DIR}/docs)
configure_file(fdmd.service.in ${CMAKE_CURRENT_BINARY_DIR}/fdmd.service @ONLY)
