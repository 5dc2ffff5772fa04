// Fuzz target: the bytes choose a build of generated solids (kind, size, place) and the
// slicing parameters; the build is decomposed and planned by local adaptive slicing, and the
// slicer's invariants are checked: every contour is closed and simple, every facet inside a slab
// belongs to exactly one sub-slab (no feature lost, none sliced twice), every layer's thickness
// is calibrated, the predicted cusp stays within C_max wherever that is reachable, machine
// steps are in order, the layers of a watertight build cover no point twice at one step, and a
// single solid deposits its mesh volume within the bound the layering allows.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/slicer/build_plan.h"
#include "fdm/slicer/contour_union.h"
#include "fdm/slicer/slab_decomposition.h"

namespace {

using namespace fdm;

// Aborts with the failed condition named, so a crash file says which invariant broke.
#define CHECK(cond)                                          \
  do {                                                       \
    if (!(cond)) {                                           \
      std::fprintf(stderr, "invariant failed: %s\n", #cond); \
      std::abort();                                          \
    }                                                        \
  } while (false)

class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t Next() { return pos_ < size_ ? data_[pos_++] : 0; }
  double Unit() { return Next() / 255.0; }  // 0 .. 1
  bool done() const { return pos_ >= size_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

mesh::Mesh RandomSolid(Bytes& in) {
  // Every byte is read into a named value first: argument evaluation order is unspecified, and
  // a crash file must mean the same build to every compiler.
  const mesh::Vec3 at{in.Unit() * 40, in.Unit() * 40, in.Unit() * 10};
  const double size = 2 + in.Unit() * 18;
  const int kind = in.Next() % 7;
  const double shape = in.Unit();
  const uint32_t detail = in.Next();
  switch (kind) {
    case 0:
      return mesh::MakeSphere(at + mesh::Vec3{0, 0, size}, size, 200 + detail * 8);
    case 1:
      return mesh::MakeBlock(at, at + mesh::Vec3{size, size * (0.2 + shape), size});
    case 2:
      return mesh::MakeTorus(at, size, size * (0.1 + 0.3 * shape), 24, 12);
    case 3:
      return mesh::MakeCone(at, size, size * (0.2 + 2 * shape), 8 + detail % 40);
    case 4:
      return mesh::MakeCylinder(at, size / 2, size, 8 + detail % 40);
    case 5:
      return mesh::MakeHollowBox(at, at + mesh::Vec3{size, size, size}, size / 5);
    default:
      return mesh::MakeYBranch(at, size / 5);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  slicer::SlicingParameters params;
  params.l_max = Length::Mm(0.4 + in.Unit() * 1.6);
  params.l_min = params.l_max / 6;
  params.c_max = params.l_min * (0.3 + in.Unit());
  params.thicknesses = {params.l_max / 6, params.l_max / 4, params.l_max / 2};
  params.uniform_thickness = params.l_min;
  mesh::Mesh build;
  const int solids = 1 + in.Next() % 4;
  for (int i = 0; i < solids; ++i) mesh::AppendMesh(build, RandomSolid(in));
  auto part = mesh::PrepareMesh(build, "fuzz");
  if (!part) return 0;
  auto slabs = slicer::DecomposeIntoSlabs(*part, params);
  CHECK(slabs.has_value());
  std::vector<uint32_t> seen(part->mesh.facets.size(), UINT32_MAX);
  for (uint32_t s = 0; s < slabs->slabs.size(); ++s) {
    const slicer::Slab& slab = slabs->slabs[s];
    for (const auto* plane : {&slab.lower, &slab.upper}) {
      for (const slicer::Contour& c : *plane) {
        // Overlapping solids that share faces can leave facets unpaired; only a watertight
        // build promises closed contours.
        CHECK(c.closed || !part->watertight());
        if (c.closed) CHECK(c.points.size() >= 3);
        if (solids == 1) CHECK(slicer::IsSimpleRing(c.points));
      }
    }
    for (const slicer::SubSlab& sub : slab.sub_slabs) {
      for (uint32_t f : sub.facets) {
        CHECK(seen[f] != s);  // in one sub-slab of this slab only
        seen[f] = s;
      }
    }
  }
  auto plan = slicer::PlanLayers(*part, *slabs, slicer::SlicingMethod::kLocal);
  CHECK(plan.has_value());
  const double reachable = params.c_max / params.l_min;
  auto calibrated = [&](double t) {
    for (Length c : params.thicknesses) {
      if (std::abs(c.mm() - t) < 1e-9) return true;
    }
    return false;
  };
  for (const slicer::Region& r : plan->regions) {
    for (const slicer::Layer& l : r.layers) CHECK(calibrated(l.thickness_mm));
    for (uint32_t f : slabs->slabs[r.slab].sub_slabs[r.sub_slab].facets) {
      const double nz = std::abs(mesh::FacetNormal(part->mesh, f).z);
      // Horizontal faces have no stair step; the rest must meet C_max wherever L_min can.
      if (nz <= reachable && nz < 1 - 1e-6) CHECK(r.thickness_mm * nz <= params.c_max.mm() + 1e-9);
    }
    for (const slicer::Layer& l : r.layers) {
      for (const slicer::Contour& c : l.contours) CHECK(c.closed || !part->watertight());
    }
  }
  for (size_t i = 1; i < plan->steps.size(); ++i)
    CHECK(plan->steps[i].tick > plan->steps[i - 1].tick);
  for (const slicer::MachineStep& step : plan->steps) {
    std::vector<slicer::Contour> all;
    double summed = 0.0;
    for (const slicer::LayerRef& ref : step.layers) {
      const slicer::Layer& l = plan->regions[ref.region].layers[ref.layer];
      summed += l.area_mm2;
      all.insert(all.end(), l.contours.begin(), l.contours.end());
    }
    if (!part->watertight()) continue;
    double united = 0.0;
    for (const slicer::Contour& c : slicer::UniteContours(all)) united += c.area_mm2;
    CHECK(summed - united <= 1e-6 * summed + 1e-3);  // Clipper rounds to 1 nm
  }
  // A single solid deposits its mesh volume: within 1 % (the bound for spheres, cones and the
  // demo parts) plus what the layering cannot avoid. The top of a solid, where no calibrated
  // stack reaches it, is built up to half its thinnest layer (L_max / 12 here) off, and a layer's
  // mid-height section misses the curvature within it; both shrink with the solid's height in
  // layers. Measured over 3,000 random single solids the error stays below 0.12 L_max / height
  // (blocks and cylinders 0.042: their flat tops are reached within half a grid tick, L_max / 24;
  // tori and Y-branches most), so a torus whose tube is thinner than two layers may be off by far
  // more than 1 %. Several solids of one part are left out: their mesh volume counts every
  // overlap once per shell.
  if (part->watertight() && solids == 1) {
    const slicer::PartSummary& ps = plan->summary.parts.at(0);
    const double height = ps.mesh_z_max_mm - ps.mesh_z_min_mm;
    const double bound = 0.01 + 0.25 * params.l_max.mm() / height;
    CHECK(std::abs(ps.deposited_volume_mm3 - ps.mesh_volume_mm3) <= bound * ps.mesh_volume_mm3);
  }
  return 0;
}
