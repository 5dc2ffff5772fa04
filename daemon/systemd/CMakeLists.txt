# fdm_systemd: what fdmd needs of systemd. The notification protocol (readiness, reload, stop,
# status, watchdog) through libsystemd's sd_notify, the watchdog the unit asks for, and log lines
# that the journal reads with their priority.
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(fdm_systemd STATIC src/notify.cc src/watchdog.cc src/logger.cc)
target_include_directories(fdm_systemd PUBLIC include)
target_link_libraries(fdm_systemd PUBLIC fdm_common PRIVATE PkgConfig::LIBSYSTEMD fdm_warnings)
