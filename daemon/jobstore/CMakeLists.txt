# fdm_jobstore: fdmd's durable job queue (SQLite in the state directory) and its content-addressed
# part files. SQLite stays inside src/.
add_library(fdm_jobstore STATIC src/job_state.cc src/part_store.cc src/schema.cc src/job_store.cc)
target_include_directories(fdm_jobstore PUBLIC include PRIVATE src)
target_link_libraries(fdm_jobstore PUBLIC fdm_common PRIVATE fdm_sqlite fdm_hwlink_protocol fdm_warnings)
