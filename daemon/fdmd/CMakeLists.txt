# fdmd: the daemon. Today it checks its configuration (--check); serving comes with the API.
add_executable(fdmd main.cc)
target_compile_definitions(fdmd PRIVATE FDM_VERSION="${PROJECT_VERSION}")
target_link_libraries(fdmd PRIVATE fdm_daemon_config fdm_warnings)
install(TARGETS fdmd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
