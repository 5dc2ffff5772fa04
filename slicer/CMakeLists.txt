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

# fdm_slicer: plane slicing, thick slabs, contour matching, sub-slabs, layer plans, exporters.
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)
add_library(fdm_slicer
  src/slicer/geometry2d.cc
  src/slicer/slicing_parameters.cc
  src/slicer/height_grid.cc
  src/slicer/plane_slicer.cc
  src/slicer/clipper_contour.cc
  src/slicer/contour_union.cc
  src/slicer/slab_decomposition.cc
  src/slicer/build_plan.cc
  src/slicer/split_layers.cc
  src/slicer/build_layout.cc
  src/slicer/plan_writers.cc)
target_include_directories(fdm_slicer PUBLIC include)
target_link_libraries(fdm_slicer PUBLIC fdm_mesh PRIVATE PkgConfig::POLYCLIPPING fdm_warnings)

# fdm_roads: a layer's contours into roads (perimeters, contour or raster fill, gap fill) with
# the flow of each road from the FlowModel; travel ordering; the checks the tests apply.
add_library(fdm_roads
  src/roads/clipper_paths.cc
  src/roads/road.cc
  src/roads/road_options.cc
  src/roads/layer_roads.cc
  src/roads/road_order.cc
  src/roads/road_checks.cc)
target_include_directories(fdm_roads PUBLIC include)
target_link_libraries(fdm_roads PUBLIC fdm_slicer PRIVATE PkgConfig::POLYCLIPPING fdm_warnings)
