# Warning flags shared by every target of the project.
add_library(fdm_warnings INTERFACE)
target_compile_options(fdm_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(fdm_warnings INTERFACE -Wthread-safety)
endif()
