# fdm_roads: single layers (containment, coverage, overlap, flow, volume, seams, slivers), travel
# ordering, and roads on every layer of real slicer plans. The flow model is calibdb's, over its
# default curves, so these tests need the calibration database.
if(NOT TARGET fdm_calibdb)
  return()
endif()
add_executable(roads_test
  layer_roads_test.cc
  plan_roads_test.cc
  road_order_test.cc)
target_link_libraries(roads_test PRIVATE fdm_roads fdm_calibdb fdm_meshgen fdm_warnings
                      GTest::gtest_main)
gtest_discover_tests(roads_test TEST_PREFIX "roads.")
