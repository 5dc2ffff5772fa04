# Benchmarks of the machine link (included by bench/CMakeLists.txt).
# link_codec_bench: Google Benchmark of CRC, framing, command encoding and the sessions.
# link_paced_bench: the link end to end on a virtual serial line at 115200 and 250000 baud,
# against an ASCII line-number-and-checksum ping-pong baseline, and on a noisy line (bit error
# rate 1e-4, 1 % of bytes dropped, both ways) beside the clean one; prints PASS/FAIL per target.
add_executable(link_codec_bench ${CMAKE_CURRENT_SOURCE_DIR}/link_codec_bench.cc)
target_link_libraries(link_codec_bench PRIVATE fdm_hwlink_protocol fdm_warnings
                      benchmark::benchmark)

add_executable(link_paced_bench ${CMAKE_CURRENT_SOURCE_DIR}/link_paced_bench.cc)
target_link_libraries(link_paced_bench PRIVATE fdm_hwlink_protocol fdm_warnings)

# link_decode_bench: writes a large recording for measuring `fdmctl link decode` on it.
add_executable(link_decode_bench ${CMAKE_CURRENT_SOURCE_DIR}/link_decode_bench.cc)
target_link_libraries(link_decode_bench PRIVATE fdm_hwlink_protocol fdm_warnings)
