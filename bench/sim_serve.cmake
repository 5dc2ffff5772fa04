# sim_serve_bench: fdm-sim serve against a host streaming at 250000 baud over a real pty:
# commands per second received against the line's capacity, and the simulator's CPU seconds
# per wall second (included by bench/CMakeLists.txt).
add_executable(sim_serve_bench ${CMAKE_CURRENT_SOURCE_DIR}/sim_serve_bench.cc)
target_link_libraries(sim_serve_bench PRIVATE fdm_sim_serve fdm_hwlink fmt::fmt fdm_warnings)
