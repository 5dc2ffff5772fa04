find_package(benchmark REQUIRED)

add_executable(mesh_bench mesh_bench.cc)
target_link_libraries(mesh_bench PRIVATE fdm_mesh fdm_meshgen fdm_warnings benchmark::benchmark)

add_executable(slicer_bench slicer_bench.cc)
target_link_libraries(slicer_bench PRIVATE fdm_slicer fdm_meshgen fdm_warnings benchmark::benchmark)

# Benchmarks of the machine link live in their own file.
include(${CMAKE_CURRENT_SOURCE_DIR}/hwlink.cmake)

if(TARGET fdm_calibdb)
  add_executable(calib_bench calib_bench.cc)
  target_link_libraries(calib_bench PRIVATE fdm_calibdb fdm_warnings benchmark::benchmark)
endif()

# Roads per layer against the part's size, and the pipeline against PrusaSlicer
# (plan_vs_prusaslicer.sh, run by hand).
if(TARGET fdm_calibdb)
  add_executable(roads_bench roads_bench.cc)
  target_link_libraries(roads_bench PRIVATE fdm_roads fdm_calibdb fdm_warnings
                        benchmark::benchmark)
endif()

# fdmd's job store: list, show and next runnable with 1,000 jobs; checkpoint writes per second.
add_executable(jobstore_bench jobstore_bench.cc)
target_link_libraries(jobstore_bench PRIVATE fdm_jobstore fdm_warnings benchmark::benchmark)
# The simulator (bench/sim_bench.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/sim_bench.cmake)

# The simulator serving a link (fdm-sim serve) against a streaming host.
include(${CMAKE_CURRENT_SOURCE_DIR}/sim_serve.cmake)
# The API transport: a small JSON GET over the Unix socket (p50, p99) and the idle server's memory.
find_package(Boost 1.74 REQUIRED)
add_executable(api_bench api_bench.cc)
target_link_libraries(api_bench PRIVATE fdm_api Boost::headers Threads::Threads fdm_warnings
                      benchmark::benchmark)
# fdmd's API endpoints over 1,000 jobs: list, detail, status, machines through the real server.
add_executable(api_latency_bench api_latency_bench.cc)
target_link_libraries(api_latency_bench PRIVATE fdm_routes Boost::headers Threads::Threads
                      fdm_warnings benchmark::benchmark)
