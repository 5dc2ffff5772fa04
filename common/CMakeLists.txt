# fdm_common: Status/Result, units of length, JSON output, bounded input, UTF-8. Depends on
# libfmt only (the one formatting facility of the project).
add_library(fdm_common
  src/status.cc
  src/units.cc
  src/json_writer.cc
  src/input_file.cc
  src/utf8.cc
  src/atomic_file.cc
  src/large_vector.cc)
target_include_directories(fdm_common PUBLIC include)
target_link_libraries(fdm_common PUBLIC fmt::fmt PRIVATE fdm_warnings)

add_subdirectory(sqlite)  # fdm_sqlite: the shared SQLite wrapper
