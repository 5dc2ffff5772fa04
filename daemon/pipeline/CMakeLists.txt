# fdm_pipeline: the job pipeline as a library, for fdmctl and the daemon: parts in, placed and
# sliced by a method; every region's layers into roads with the flow of the region's calibrated
# thickness; the machine program (hwlink's commands, program file), the build-time estimate,
# G-code, pictures and a report out. Knows no SQLite: the flow model is given (calibdb's, loaded
# by the caller), except in calibdb_profile.cc, built when the calibration database is.
add_library(fdm_pipeline
  src/build_profile.cc
  src/time_estimate.cc
  src/program_builder.cc
  src/gcode_writer.cc
  src/band_plan.cc
  src/pipeline.cc
  src/pictures.cc
  src/report.cc
  src/job_output.cc)
target_include_directories(fdm_pipeline PUBLIC include)
target_link_libraries(fdm_pipeline PUBLIC fdm_roads fdm_slicer fdm_hwlink_protocol
                      PRIVATE Threads::Threads fdm_warnings)

# Profiles and flow models from the calibration database, when it is built.
if(TARGET fdm_calibdb)
  target_sources(fdm_pipeline PRIVATE src/calibdb_profile.cc src/calibration_block_program.cc)
  target_link_libraries(fdm_pipeline PUBLIC fdm_calibdb)
  target_compile_definitions(fdm_pipeline PUBLIC FDM_PIPELINE_CALIBDB=1)
endif()
