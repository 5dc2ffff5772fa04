# fdm_common: Status/Result, units of length, JSON output. Depends on nothing.
add_library(fdm_common
  src/status.cc
  src/units.cc
  src/json_writer.cc
  src/mapped_file.cc
  src/atomic_file.cc
  src/large_vector.cc)
target_include_directories(fdm_common PUBLIC include)
target_link_libraries(fdm_common PRIVATE fdm_warnings)
