# fdm_mesh: STL reading and writing, welding, topology, shells and orientation, hole filling.
add_library(fdm_mesh
  src/mesh/mesh.cc
  src/mesh/stl_reader.cc
  src/mesh/stl_writer.cc
  src/mesh/weld.cc
  src/mesh/topology.cc
  src/mesh/shells.cc
  src/mesh/hole_filling.cc
  src/mesh/mesh_loader.cc
  src/mesh/mesh_report.cc)
target_include_directories(fdm_mesh PUBLIC include)
target_link_libraries(fdm_mesh PUBLIC fdm_common PRIVATE fdm_warnings)

# fdm_meshgen: procedural test and demo parts (spheres, blocks, tori, nested shells, ...).
add_library(fdm_meshgen src/mesh/mesh_generators.cc)
target_include_directories(fdm_meshgen PUBLIC include)
target_link_libraries(fdm_meshgen PUBLIC fdm_mesh PRIVATE fdm_warnings)
