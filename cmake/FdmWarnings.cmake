# Warning flags shared by every target of the project.
add_library(fdm_warnings INTERFACE)
target_compile_options(fdm_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # Lock annotations (fdm/common/thread_annotations.h) are checked, and a broken one fails the
  # build: data touched without the mutex that guards it, a lock taken twice or never released.
  target_compile_options(fdm_warnings INTERFACE -Wthread-safety -Werror=thread-safety)
endif()
