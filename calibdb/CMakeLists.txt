# fdm_calibdb: the calibration database (SQLite) and the flow models fitted from it. Implements
# the slicer's FlowModel interface; SQLite and Eigen stay inside src/, so neither reaches the
# slicer or any other user of the public headers.
find_package(SQLite3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)

add_library(fdm_calibdb
  src/schema.cc
  src/database_file.cc
  src/validate.cc
  src/parameter_set.cc
  src/records.cc
  src/calibration_block.cc
  src/flow_curve.cc
  src/fitting.cc
  src/thickness_steps.cc
  src/residuals.cc
  src/measurement_sheet.cc
  src/defaults.cc
  src/rows.cc
  src/database_impl.cc
  src/database.cc
  src/database_import.cc
  src/stored_flow_model.cc
  src/csv_tokenizer.cc
  src/exchange_validate.cc
  src/exchange_json.cc
  src/exchange_csv.cc
  src/exchange.cc)
# The FlowModel interface is header-only in the slicer's include tree; calibdb needs the header,
# not the slicer library.
target_include_directories(fdm_calibdb PUBLIC include ${PROJECT_SOURCE_DIR}/slicer/include
                           PRIVATE src)
target_link_libraries(fdm_calibdb PUBLIC fdm_common
                      PRIVATE fdm_sqlite Eigen3::Eigen nlohmann_json::nlohmann_json fdm_warnings)
