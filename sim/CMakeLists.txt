# fdm_sim: the simulated FDM 1600 (motion, heaters, material, the deposit's column model), the
# G-code reader, offline replay and verification against a mesh. Depends on the link protocol's
# commands and program files and on the mesh library, not on Asio, SQLite or the pipeline.
find_package(nlohmann_json REQUIRED)
add_library(fdm_sim
  src/machine_model.cc
  src/material.cc
  src/motion.cc
  src/deposit.cc
  src/machine.cc
  src/build_report.cc)
target_include_directories(fdm_sim PUBLIC include)
target_link_libraries(fdm_sim
  PUBLIC fdm_hwlink_protocol fdm_mesh
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json fdm_warnings)
target_sources(fdm_sim PRIVATE src/gcode_reader.cc)
target_sources(fdm_sim PRIVATE src/replay.cc src/verify.cc src/pictures.cc)
target_sources(fdm_sim PRIVATE src/sim_config.cc)

# fdm-sim: replay and verify here; `serve` (the link on a pty) joins the table in
# tools/fdm_sim_main.cc. Not in fuzz builds, which stop before the daemon's fdmctl_core.
if(NOT FDM_FUZZ)
  add_executable(fdm-sim
    tools/fdm_sim_main.cc
    tools/model_flags.cc
    tools/replay_command.cc)
  target_compile_definitions(fdm-sim PRIVATE FDM_VERSION="${PROJECT_VERSION}")
  target_link_libraries(fdm-sim PRIVATE fdm_sim fdmctl_core fmt::fmt nlohmann_json::nlohmann_json
                        fdm_warnings)
  install(TARGETS fdm-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# fdm_sim_serve: `fdm-sim serve`, the simulated machine on a pty: the real MachineSession
# carried by hwlink's SerialTransport, paced to the baud rate, with injected faults and a
# control socket (JSON lines).
add_library(fdm_sim_serve
  src/link_settings.cc
  src/link_noise.cc
  src/pty_device.cc
  src/control_socket.cc
  src/serve_endpoint.cc
  src/serve.cc)
target_include_directories(fdm_sim_serve PUBLIC include)
target_link_libraries(fdm_sim_serve
  PUBLIC fdm_sim fdm_hwlink
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json Threads::Threads util fdm_warnings)
if(TARGET fdm-sim)
  target_sources(fdm-sim PRIVATE tools/serve_command.cc)
  target_link_libraries(fdm-sim PRIVATE fdm_sim_serve)
endif()
