include(GoogleTest)
find_package(GTest REQUIRED)

# The shared test models (real STL files) live beside the project; tests that use them skip
# when the folder is absent.
get_filename_component(FDM_SHARED_MODELS "${PROJECT_SOURCE_DIR}/../shared/models/stl-models"
                       ABSOLUTE)

# Links a test binary that reads the shared test models to `ARGN` and GoogleTest, tells it where
# the models are, and registers its tests.
function(fdm_model_test target)
  target_link_libraries(${target} PRIVATE ${ARGN} fdm_warnings GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE FDM_SHARED_MODELS="${FDM_SHARED_MODELS}")
  gtest_discover_tests(${target})
endfunction()

add_executable(common_test
  common/status_test.cc
  common/units_test.cc
  common/json_writer_test.cc
  common/input_file_test.cc
  common/utf8_test.cc
  common/atomic_file_test.cc)
target_link_libraries(common_test PRIVATE fdm_common fdm_warnings GTest::gtest_main Threads::Threads)
gtest_discover_tests(common_test)

add_executable(mesh_test
  mesh/stl_reader_test.cc
  mesh/stl_writer_test.cc
  mesh/weld_test.cc
  mesh/topology_test.cc
  mesh/shells_test.cc
  mesh/hole_filling_test.cc
  mesh/shared_models_test.cc
  mesh/mesh_generators_test.cc)
fdm_model_test(mesh_test fdm_mesh fdm_meshgen)

add_executable(slicer_test
  slicer/plane_slicer_test.cc
  slicer/slab_decomposition_test.cc
  slicer/build_plan_test.cc
  slicer/plan_writers_test.cc
  slicer/build_layout_test.cc
  slicer/key_heights_test.cc
  slicer/shared_models_slicing_test.cc)
fdm_model_test(slicer_test fdm_slicer fdm_meshgen)

add_subdirectory(fuzz)
add_subdirectory(cli)
if(FDM_CALIBDB)
  add_subdirectory(calibdb)
endif()
add_subdirectory(hwlink)
add_subdirectory(roads)
add_subdirectory(pipeline)
add_subdirectory(sqlite)
add_subdirectory(daemon)  # fdmd: configuration and job store
add_subdirectory(fdmd)  # fdmd's daemon core against simulated machines
add_subdirectory(sim)
add_subdirectory(api)
add_subdirectory(systemd)  # fdm_systemd, the unit, cmake --install
add_subdirectory(routes)  # fdmd's API endpoints
