# Run by `cmake --install` (systemd/CMakeLists.txt): writes fdmd.service from fdmd.service.in with
# the directories of this install, under CMAKE_INSTALL_PREFIX as the install sets it. DESTDIR is
# a staging root, not part of the paths the unit names.
foreach(dir BINDIR DOCDIR)
  cmake_path(ABSOLUTE_PATH FDM_${dir} BASE_DIRECTORY "${CMAKE_INSTALL_PREFIX}" NORMALIZE
             OUTPUT_VARIABLE FDM_FULL_${dir})
endforeach()
configure_file("${FDM_UNIT_IN}" "${FDM_UNIT_OUT}" @ONLY)
