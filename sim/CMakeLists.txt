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
