cmake_minimum_required(VERSION 3.25)
project(fdmd VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(FDM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FDM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(FDM_BENCH "Build the benchmarks" ON)
option(FDM_CALIBDB "Build the calibration database" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(GNUInstallDirs)  # cmake --install: bin, etc, share/doc under the prefix
include(cmake/FdmWarnings.cmake)
include(cmake/FdmSanitizers.cmake)
if(FDM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FDM_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Instrument everything for coverage; the fuzz targets add the libFuzzer driver.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)

enable_testing()

add_subdirectory(common)
add_subdirectory(slicer)
if(FDM_CALIBDB)
  add_subdirectory(calibdb)
endif()
add_subdirectory(hwlink)
add_subdirectory(sim)  # before the fuzz return: the G-code fuzz target links fdm_sim
if(FDM_FUZZ)
  add_subdirectory(tests/fuzz)  # only the fuzz targets
  return()
endif()
add_subdirectory(daemon)
add_subdirectory(systemd)  # the unit, udev rule, sysusers file and example config, installed
add_subdirectory(tests)
if(FDM_BENCH)
  add_subdirectory(bench)
endif()
