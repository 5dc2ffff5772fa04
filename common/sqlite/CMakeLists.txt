# fdm_sqlite: the RAII layer over the SQLite C API that the calibration database and the job store
# share. Its users link it PRIVATE, so SQLite stays out of their public headers.
find_package(SQLite3 REQUIRED)
add_library(fdm_sqlite STATIC src/sqlite.cc)
target_include_directories(fdm_sqlite PUBLIC include)
target_link_libraries(fdm_sqlite PUBLIC fdm_common SQLite::SQLite3 PRIVATE fdm_warnings)
