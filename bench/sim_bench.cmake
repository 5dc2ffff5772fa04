# sim_bench: the simulator's deposition rate and the demo build's replay (included by
# bench/CMakeLists.txt). It plans the demo build with the pipeline, which the simulator itself
# does not link.
if(TARGET fdm_calibdb AND TARGET fdm_pipeline)
  add_executable(sim_bench ${CMAKE_CURRENT_SOURCE_DIR}/sim_bench.cc)
  target_link_libraries(sim_bench PRIVATE fdm_sim fdm_pipeline fdm_calibdb fdm_meshgen
                        fdm_warnings benchmark::benchmark)
endif()
