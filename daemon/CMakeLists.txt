add_subdirectory(pipeline)  # fdm_pipeline: the job pipeline, for fdmctl and fdmd
add_subdirectory(api)  # fdm_api: the HTTP transport of fdmd's API, and its client

# fdmctl's command-line parser and output folders, a library of their own so their unit tests
# (tests/cli) link them without the commands.
add_library(fdmctl_core STATIC fdmctl/args.cc fdmctl/output_folder.cc)
target_include_directories(fdmctl_core PUBLIC fdmctl)
target_link_libraries(fdmctl_core PUBLIC fdm_common PRIVATE fdm_warnings)

# fdmctl: the command-line client (offline part tools now; the daemon's client later). slice and
# plan run their jobs through the pipeline library, with the flags and the run of job_*.cc.
add_executable(fdmctl
  fdmctl/main.cc
  fdmctl/info_command.cc
  fdmctl/generate_command.cc
  fdmctl/job_flags.cc
  fdmctl/job_run.cc
  fdmctl/slice_command.cc
  fdmctl/plan_command.cc)
target_compile_definitions(fdmctl PRIVATE FDM_VERSION="${PROJECT_VERSION}")
target_link_libraries(fdmctl PRIVATE fdmctl_core fdm_mesh fdm_meshgen fdm_slicer fdm_pipeline
                      fdm_warnings)
install(TARGETS fdmctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# fdmctl calib: the calibration database. Without it (FDM_CALIBDB=OFF) the command says so.
if(TARGET fdm_calibdb)
  target_sources(fdmctl PRIVATE fdmctl/calib_command.cc fdmctl/calib_output.cc
                 fdmctl/calib_plot.cc)
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(fdmctl PRIVATE fdm_calibdb nlohmann_json::nlohmann_json)
else()
  target_sources(fdmctl PRIVATE fdmctl/calib_unavailable.cc)
endif()

# fdmctl drive (and calib build): a machine driven through fdmd's API.
target_sources(fdmctl PRIVATE fdmctl/drive_client.cc fdmctl/drive_command.cc fdmctl/quantities.cc)
target_link_libraries(fdmctl PRIVATE fdm_api)
if(TARGET fdm_calibdb)
  target_sources(fdmctl PRIVATE fdmctl/calib_build.cc)
endif()

# fdmctl machines and fdmctl link: USB discovery and recorded-session decoding.
target_sources(fdmctl PRIVATE fdmctl/machines_command.cc fdmctl/link_command.cc)
target_link_libraries(fdmctl PRIVATE fdm_hwlink)

# fdmctl as fdmd's client: the connection, its errors and exit codes, start times, progress and
# following a job's events (a library of its own so tests/cli links it), and the job commands.
add_library(fdmctl_client STATIC fdmctl/daemon_client.cc fdmctl/start_time.cc
            fdmctl/progress_bar.cc fdmctl/job_text.cc fdmctl/job_follow.cc)
target_include_directories(fdmctl_client PUBLIC fdmctl)
target_link_libraries(fdmctl_client PUBLIC fdmctl_core fdm_api PRIVATE Threads::Threads
                      fdm_warnings)
target_sources(fdmctl PRIVATE fdmctl/job_commands.cc fdmctl/status_command.cc)
# submit bounds a part by the largest queue.max_parts_mib fdmd's configuration takes.
target_link_libraries(fdmctl PRIVATE fdmctl_client fdm_daemon_config)

# fdmd: its configuration, its durable job store, and the daemon itself.
add_subdirectory(json_type) # fdm_json_type: a JSON value's type named for messages
add_subdirectory(config)    # fdm_daemon_config
add_subdirectory(jobstore)  # fdm_jobstore
add_subdirectory(systemd)   # fdm_systemd: sd_notify, the watchdog, journal-aware logging
add_subdirectory(routes)    # fdm_routes: the API's endpoints
add_subdirectory(fdmd)      # fdmd
