#include "fdm/slicer/slab_decomposition.h"

#include <clipper.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include "clipper_contour.h"
#include "fdm/common/union_find.h"

namespace fdm::slicer {
namespace {

constexpr double kHorizontal = 1.0 - 1e-6;  // |n_z| above this: a horizontal facet
constexpr double kClipperScale = 1e6;       // Clipper works in integers: nanometres
constexpr double kOnGridMm = 1e-6;          // a drawn height this close to a grid tick is on it
constexpr double kOverlapAreaMm2 = 1e-4;    // shells of one part sharing more area overlap

ClipperLib::Path ToClipper(const Contour& c) { return internal::ToClipperPath(c, kClipperScale); }

// The virtual test: do the xy projections of the two contours overlap, within `tolerance`?
bool ProjectionsOverlap(const Contour& a, const Contour& b, double tolerance_mm) {
  if (a.bounds.DistanceTo(b.bounds) > tolerance_mm) return false;
  ClipperLib::Paths grown{ToClipper(a)};
  if (tolerance_mm > 0) {
    ClipperLib::ClipperOffset offset;
    offset.AddPath(grown[0], ClipperLib::jtRound, ClipperLib::etClosedPolygon);
    offset.Execute(grown, tolerance_mm * kClipperScale);
  }
  ClipperLib::Clipper clipper;
  clipper.AddPaths(grown, ClipperLib::ptSubject, true);
  clipper.AddPath(ToClipper(b), ClipperLib::ptClip, true);
  ClipperLib::Paths overlap;
  clipper.Execute(ClipperLib::ctIntersection, overlap, ClipperLib::pftNonZero,
                  ClipperLib::pftNonZero);
  return !overlap.empty();
}

// Works through the slabs of one part; keeps per-facet scratch arrays between slabs.
class Decomposer {
 public:
  Decomposer(const mesh::PreparedMesh& part, const SlicingParameters& params,
             const std::vector<uint32_t>& shell_part)
      : part_(part), params_(params), shell_part_(shell_part), slicer_(part) {
    const size_t nf = part.mesh.facets.size();
    local_.assign(nf, 0);
    mark_.assign(nf, 0);
    upper_of_.assign(nf, 0);
  }

  Result<SlabDecomposition> Run() {
    SlabDecomposition out;
    out.params = params_;
    const mesh::Box3 box = mesh::Bounds(part_.mesh);
    out.z0_mm = box.min.z;
    FDM_ASSIGN_OR_RETURN(out.grid, HeightGrid::For(params_, box.min.z));
    PlacePlanes(out.grid, box.max.z);
    const size_t n = plane_ticks_.size() - 1;
    BucketFacets(n);
    out.slabs.resize(n);
    for (size_t s = 0; s < n; ++s) {
      Slab& slab = out.slabs[s];
      slab.tick_lo = plane_ticks_[s];
      slab.tick_hi = plane_ticks_[s + 1];
      slab.z_lo_mm = plane_z_[s];
      slab.z_hi_mm = plane_z_[s + 1];
      slab.z_hi_target_mm = plane_target_[s + 1];
      DecomposeSlab(slab, Bucket(s));
      for (const Contour& c : slab.lower) out.open_contours += !c.closed;
      for (const Contour& c : slab.upper) out.open_contours += !c.closed;
    }
    out.key_heights_mm = key_heights_;
    for (auto& [pair, overlap] : overlaps_) out.part_overlaps.push_back(overlap);
    return out;
  }

 private:
  // The part's input part (file), for the multiple-part test and the merging of overlaps.
  uint32_t PartOf(uint32_t shell) const {
    if (shell_part_.empty()) return 0;
    return shell < shell_part_.size() ? shell_part_[shell] : UINT32_MAX;
  }

  // The slab planes: every L_max from the lowest point, the key heights (horizontal faces) and
  // the build's top, all on the height grid. A plane of the L_max spacing closer than the
  // thinnest layer to a key height gives way to it, so no slab is thinner than that layer
  // unless two key heights are.
  void PlacePlanes(const HeightGrid& grid, double z_top_mm) {
    const int64_t top = std::max<int64_t>(1, grid.TickAt(z_top_mm));
    int64_t thinnest = grid.ticks_per_slab;
    for (Length t : params_.thicknesses) thinnest = std::min(thinnest, grid.Ticks(t));
    // Key heights, with the drawn height of each (exact where it lies on the grid).
    std::map<int64_t, double> keys;
    for (uint32_t f = 0; f < part_.mesh.facets.size(); ++f) {
      if (slicer_.abs_nz(f) < kHorizontal) continue;
      const double z = 0.5 * (slicer_.z_min(f) + slicer_.z_max(f));
      const int64_t k = grid.TickAt(z);
      if (k <= 0 || k >= top) continue;
      keys.emplace(k, z);
    }
    keys.emplace(top, z_top_mm);
    // Each plane: its height (the drawn one where that lies on the grid) and the drawn height
    // the layers below it aim for.
    auto on_grid = [&](int64_t k, double drawn) {
      return std::abs(grid.Z(k) - drawn) < kOnGridMm ? drawn : grid.Z(k);
    };
    std::map<int64_t, std::pair<double, double>> planes;
    for (const auto& [k, drawn] : keys) planes.emplace(k, std::pair{on_grid(k, drawn), drawn});
    planes.emplace(0, std::pair{grid.z0_mm, grid.z0_mm});
    for (int64_t k = grid.ticks_per_slab; k < top; k += grid.ticks_per_slab) {
      auto next = keys.lower_bound(k);  // the top is a key too
      bool near_key = next != keys.end() && next->first != k && next->first - k < thinnest;
      if (next != keys.begin()) near_key |= k - std::prev(next)->first < thinnest;
      if (next != keys.end() && next->first == k) near_key = false;
      if (!near_key) planes.emplace(k, std::pair{grid.Z(k), grid.Z(k)});
    }
    plane_ticks_.clear();
    plane_z_.clear();
    plane_target_.clear();
    for (const auto& [tick, z] : planes) {
      plane_ticks_.push_back(tick);
      plane_z_.push_back(z.first);
      plane_target_.push_back(z.second);
    }
    key_heights_.clear();
    for (const auto& [tick, z] : keys) {
      if (tick != top) key_heights_.push_back(z);
    }
  }

  std::span<const uint32_t> Bucket(size_t s) const {
    return {bucket_facets_.data() + bucket_start_[s], bucket_start_[s + 1] - bucket_start_[s]};
  }

  // Lists, for every slab, the facets that reach into its open interval (z_lo, z_hi).
  void BucketFacets(size_t n) {
    const uint32_t nf = static_cast<uint32_t>(part_.mesh.facets.size());
    auto slab_of = [&](double z) {
      auto it = std::upper_bound(plane_z_.begin(), plane_z_.end(), z);
      const auto s = static_cast<ptrdiff_t>(it - plane_z_.begin()) - 1;
      return static_cast<size_t>(std::clamp<ptrdiff_t>(s, 0, static_cast<ptrdiff_t>(n - 1)));
    };
    auto range = [&](uint32_t f, size_t& lo, size_t& hi) {
      lo = slab_of(slicer_.z_min(f));
      hi = slab_of(slicer_.z_max(f));
    };
    auto inside = [&](uint32_t f, size_t s) {
      return slicer_.z_max(f) > plane_z_[s] && slicer_.z_min(f) < plane_z_[s + 1];
    };
    bucket_start_.assign(n + 1, 0);
    for (uint32_t f = 0; f < nf; ++f) {
      size_t lo, hi;
      range(f, lo, hi);
      for (size_t s = lo; s <= hi; ++s) bucket_start_[s + 1] += inside(f, s);
    }
    for (size_t s = 0; s < n; ++s) bucket_start_[s + 1] += bucket_start_[s];
    bucket_facets_.resize(bucket_start_[n]);
    std::vector<size_t> fill(bucket_start_.begin(), bucket_start_.end() - 1);
    for (uint32_t f = 0; f < nf; ++f) {
      size_t lo, hi;
      range(f, lo, hi);
      for (size_t s = lo; s <= hi; ++s) {
        if (inside(f, s)) bucket_facets_[fill[s]++] = f;
      }
    }
  }

  bool NextStamp() {
    if (++stamp_ == 0) {
      std::fill(mark_.begin(), mark_.end(), 0);
      stamp_ = 1;
    }
    return true;
  }

  // Labels the pieces of surface inside the slab: facets joined across edges that themselves
  // reach into the slab. Returns the number of pieces; local_[f] is a facet's piece.
  uint32_t LabelPieces(const Slab& slab, std::span<const uint32_t> facets) {
    NextStamp();
    for (size_t i = 0; i < facets.size(); ++i) {
      mark_[facets[i]] = stamp_;
      local_[facets[i]] = static_cast<uint32_t>(i);
    }
    UnionFind uf(facets.size());
    const auto& m = part_.mesh;
    for (size_t i = 0; i < facets.size(); ++i) {
      const uint32_t f = facets[i];
      for (uint32_t k = 0; k < 3; ++k) {
        mesh::SideRef n = part_.topology.neighbor(f, k);
        if (!n.valid() || n.facet() < f || mark_[n.facet()] != stamp_) continue;
        double za = m.corner(f, static_cast<int>(k)).z;
        double zb = m.corner(f, static_cast<int>((k + 1) % 3)).z;
        if (std::max(za, zb) <= slab.z_lo_mm || std::min(za, zb) >= slab.z_hi_mm) continue;
        uf.Union(static_cast<uint32_t>(i), local_[n.facet()]);
      }
    }
    std::vector<uint32_t> label(facets.size(), UINT32_MAX);
    uint32_t pieces = 0;
    for (size_t i = 0; i < facets.size(); ++i) {
      uint32_t root = uf.Find(static_cast<uint32_t>(i));
      if (label[root] == UINT32_MAX) label[root] = pieces++;
      piece_of_.push_back(label[root]);
    }
    for (size_t i = 0; i < facets.size(); ++i) local_[facets[i]] = piece_of_[i];
    piece_of_.clear();
    return pieces;
  }

  // The upper contours that cross a facet of lower contour `i` (a facet spanning the slab).
  std::vector<uint32_t> DirectPartners(const Slab& slab, uint32_t i) const {
    std::vector<uint32_t> partners;
    for (uint32_t f : slab.lower[i].facets) {
      if (mark_[f] == stamp_ && upper_of_[f] != UINT32_MAX) partners.push_back(upper_of_[f]);
    }
    std::sort(partners.begin(), partners.end());
    partners.erase(std::unique(partners.begin(), partners.end()), partners.end());
    return partners;
  }

  ContourPair Judge(const Slab& slab, uint32_t i, uint32_t j, const std::vector<uint32_t>& direct) {
    const Contour& lo = slab.lower[i];
    const Contour& up = slab.upper[j];
    ContourPair p{i, j, MatchTest::kDirect, MatchOutcome::kCertain};
    if (std::binary_search(direct.begin(), direct.end(), j)) return p;
    auto verdict = [&](MatchTest t, MatchOutcome o) {
      p.decided_by = t;
      p.outcome = o;
      return p;
    };
    if (lo.is_outer() != up.is_outer()) {
      return verdict(MatchTest::kOrientation, MatchOutcome::kImpossible);
    }
    if (PartOf(lo.shell) != PartOf(up.shell)) {
      return verdict(MatchTest::kMultiplePart, MatchOutcome::kImpossible);
    }
    if (lo.bounds.DistanceTo(up.bounds) > params_.proximity.mm()) {
      return verdict(MatchTest::kProximity, MatchOutcome::kImpossible);
    }
    if (local_[lo.facets[0]] == local_[up.facets[0]]) {
      return verdict(MatchTest::kIndirect, MatchOutcome::kCertain);
    }
    if (lo.closed && up.closed && ProjectionsOverlap(lo, up, params_.virtual_tolerance.mm())) {
      return verdict(MatchTest::kVirtual, MatchOutcome::kProbable);
    }
    return verdict(MatchTest::kVirtual, MatchOutcome::kImpossible);
  }

  void DecomposeSlab(Slab& slab, std::span<const uint32_t> facets) {
    slab.lower = slicer_.Slice(slab.z_lo_mm, SectionSide::kFromAbove, facets);
    slab.upper = slicer_.Slice(slab.z_hi_mm, SectionSide::kFromBelow, facets);
    slab.lower_parent = NestContours(slab.lower);
    slab.upper_parent = NestContours(slab.upper);
    const uint32_t pieces = LabelPieces(slab, facets);
    // mark_ still flags the slab's facets; remember which upper contour crosses each facet.
    const uint32_t nl = static_cast<uint32_t>(slab.lower.size());
    const uint32_t nu = static_cast<uint32_t>(slab.upper.size());
    for (uint32_t f : facets) upper_of_[f] = UINT32_MAX;
    for (uint32_t j = 0; j < nu; ++j) {
      for (uint32_t f : slab.upper[j].facets) upper_of_[f] = j;
    }
    // Nodes: pieces, then lower contours, then upper contours.
    UnionFind groups(pieces + nl + nu);
    for (uint32_t i = 0; i < nl; ++i) {
      groups.Union(pieces + i, local_[slab.lower[i].facets[0]]);
      if (slab.lower_parent[i] >= 0) {
        groups.Union(pieces + i, pieces + static_cast<uint32_t>(slab.lower_parent[i]));
      }
    }
    for (uint32_t j = 0; j < nu; ++j) {
      groups.Union(pieces + nl + j, local_[slab.upper[j].facets[0]]);
      if (slab.upper_parent[j] >= 0) {
        groups.Union(pieces + nl + j, pieces + nl + static_cast<uint32_t>(slab.upper_parent[j]));
      }
    }
    JoinVoidsToTheirParts(facets, pieces, groups);
    std::vector<bool> probable_node(pieces + nl + nu, false);
    slab.pairs.reserve(size_t{nl} * nu);
    for (uint32_t i = 0; i < nl; ++i) {
      const std::vector<uint32_t> direct = DirectPartners(slab, i);
      for (uint32_t j = 0; j < nu; ++j) {
        ContourPair p = Judge(slab, i, j, direct);
        slab.pairs.push_back(p);
        if (p.outcome == MatchOutcome::kProbable) {
          groups.Union(pieces + i, pieces + nl + j);
          probable_node[pieces + i] = true;
        }
      }
    }
    JoinOverlapsOfOnePart(slab, facets, pieces, groups);
    AssembleSubSlabs(slab, facets, pieces, groups, probable_node);
    if (!shell_part_.empty()) {
      FindPartOverlaps(slab.lower, slab.z_lo_mm);
      FindPartOverlaps(slab.upper, slab.z_hi_mm);
    }
  }

  // Records where the solids of different parts (input files) overlap on one plane.
  void FindPartOverlaps(const std::vector<Contour>& plane, double z_mm) {
    std::map<uint32_t, std::pair<Box2, ClipperLib::Paths>> by_part;
    for (const Contour& c : plane) {
      if (!c.closed) continue;
      auto& [bounds, paths] = by_part[PartOf(c.shell)];
      if (c.is_outer()) bounds.Add(c.bounds);
      paths.push_back(ToClipper(c));
    }
    for (auto a = by_part.begin(); a != by_part.end(); ++a) {
      for (auto b = std::next(a); b != by_part.end(); ++b) {
        const Box2& ba = a->second.first;
        const Box2& bb = b->second.first;
        if (!ba.Overlaps(bb)) continue;
        ClipperLib::Clipper clipper;
        clipper.AddPaths(a->second.second, ClipperLib::ptSubject, true);
        clipper.AddPaths(b->second.second, ClipperLib::ptClip, true);
        ClipperLib::Paths overlap;
        clipper.Execute(ClipperLib::ctIntersection, overlap, ClipperLib::pftPositive,
                        ClipperLib::pftPositive);
        double area = 0.0;
        mesh::Box3 box;
        for (const auto& path : overlap) {
          area += std::abs(ClipperLib::Area(path));
          for (const ClipperLib::IntPoint& p : path) {
            box.Add(mesh::Vec3{static_cast<double>(p.X) / kClipperScale,
                               static_cast<double>(p.Y) / kClipperScale, z_mm});
          }
        }
        if (area / (kClipperScale * kClipperScale) <= kOverlapAreaMm2) continue;
        PartOverlap& o = overlaps_[{a->first, b->first}];
        o.part_a = a->first;
        o.part_b = b->first;
        o.bounds.Add(box.min);
        o.bounds.Add(box.max);
      }
    }
  }

  // The xy projection of facet `f` clipped to the slab, counter-clockwise (so that the
  // projections of a group's facets cover its footprint with positive winding wherever they
  // lie), or an empty path where it has no area (a vertical facet).
  ClipperLib::Path ProjectedFacet(const Slab& slab, uint32_t f) const {
    const auto& m = part_.mesh;
    std::vector<mesh::Vec3> poly{m.corner(f, 0), m.corner(f, 1), m.corner(f, 2)};
    // Sutherland-Hodgman against z >= z_lo and z <= z_hi.
    for (const double sign : {1.0, -1.0}) {
      const double limit = sign > 0 ? slab.z_lo_mm : slab.z_hi_mm;
      std::vector<mesh::Vec3> out;
      for (size_t i = 0; i < poly.size(); ++i) {
        const mesh::Vec3 a = poly[i], b = poly[(i + 1) % poly.size()];
        const double da = sign * (a.z - limit), db = sign * (b.z - limit);
        if (da >= 0) out.push_back(a);
        if ((da < 0) != (db < 0)) out.push_back(a + (b - a) * (da / (da - db)));
      }
      poly = std::move(out);
    }
    ClipperLib::Path path;
    for (const mesh::Vec3& v : poly) {
      path.push_back({std::llround(v.x * kClipperScale), std::llround(v.y * kClipperScale)});
    }
    if (path.size() < 3 || ClipperLib::Area(path) == 0) return {};
    if (ClipperLib::Area(path) < 0) std::reverse(path.begin(), path.end());
    return path;
  }

  // Shells of one part (one input file) that overlap or interpenetrate are one solid: groups of
  // one part whose footprints overlap become one sub-slab, so their material is laid once, at
  // one thickness (the layers then union the shells' sections). A footprint is the xy
  // projection of the group's material inside the slab: its outer contours on both planes and
  // the projections of its facets clipped to the slab (a solid bulging between the planes, such
  // as a torus cut near its equator, reaches beyond both planes' contours). Holes are left out,
  // which can only join more. The projections are made only for groups whose boxes overlap
  // another's of the same part.
  void JoinOverlapsOfOnePart(const Slab& slab, std::span<const uint32_t> facets, uint32_t pieces,
                             UnionFind& groups) {
    const uint32_t nl = static_cast<uint32_t>(slab.lower.size());
    const uint32_t nu = static_cast<uint32_t>(slab.upper.size());
    struct Footprint {
      uint32_t root = 0;
      uint32_t part = UINT32_MAX;
      Box2 bounds;
      ClipperLib::Paths paths;
      std::vector<uint32_t> facets;
      bool projected = false;
    };
    std::unordered_map<uint32_t, size_t> index;
    std::vector<Footprint> prints;
    auto print_of = [&](uint32_t node) -> Footprint& {
      const uint32_t root = groups.Find(node);
      auto [it, added] = index.emplace(root, prints.size());
      if (added) prints.push_back({root, UINT32_MAX, {}, {}, {}, false});
      return prints[it->second];
    };
    auto add_contour = [&](uint32_t node, const Contour& c) {
      Footprint& fp = print_of(node);
      if (fp.part == UINT32_MAX) fp.part = PartOf(c.shell);
      if (!c.closed || !c.is_outer()) return;
      fp.bounds.Add(c.bounds);
      fp.paths.push_back(ToClipper(c));
    };
    for (uint32_t i = 0; i < nl; ++i) add_contour(pieces + i, slab.lower[i]);
    for (uint32_t j = 0; j < nu; ++j) add_contour(pieces + nl + j, slab.upper[j]);
    for (uint32_t f : facets) {
      Footprint& fp = print_of(local_[f]);
      const uint32_t shell = part_.shells.facet_shell[f];
      if (fp.part == UINT32_MAX) fp.part = PartOf(shell);
      fp.facets.push_back(f);
      const auto& m = part_.mesh;
      for (int k = 0; k < 3; ++k) fp.bounds.Add(Point2{m.corner(f, k).x, m.corner(f, k).y});
    }
    if (prints.size() < 2) return;
    auto project = [&](Footprint& fp) {
      if (fp.projected) return;
      fp.projected = true;
      for (uint32_t f : fp.facets) {
        ClipperLib::Path path = ProjectedFacet(slab, f);
        if (!path.empty()) fp.paths.push_back(std::move(path));
      }
    };
    for (size_t a = 0; a < prints.size(); ++a) {
      for (size_t b = a + 1; b < prints.size(); ++b) {
        Footprint& pa = prints[a];
        Footprint& pb = prints[b];
        if (pa.part != pb.part || !pa.bounds.Overlaps(pb.bounds)) continue;
        if (groups.Find(pa.root) == groups.Find(pb.root)) continue;
        project(pa);
        project(pb);
        ClipperLib::Clipper clipper;
        clipper.AddPaths(pa.paths, ClipperLib::ptSubject, true);
        clipper.AddPaths(pb.paths, ClipperLib::ptClip, true);
        ClipperLib::Paths overlap;
        clipper.Execute(ClipperLib::ctIntersection, overlap, ClipperLib::pftNonZero,
                        ClipperLib::pftNonZero);
        double area = 0.0;
        for (const auto& path : overlap) area += std::abs(ClipperLib::Area(path));
        if (area / (kClipperScale * kClipperScale) > kOverlapAreaMm2)
          groups.Union(pa.root, pb.root);
      }
    }
  }

  // A void (a shell inside a part) that no plane of the slab cuts is a cavity wholly inside the
  // slab: it must be laid as a hole of the part around it, not as a region of its own. Joins
  // each void's pieces to a piece of its parent shell in this slab.
  void JoinVoidsToTheirParts(std::span<const uint32_t> facets, uint32_t pieces, UnionFind& groups) {
    const auto& shells = part_.shells;
    std::vector<uint32_t> piece_shell(pieces, mesh::kNoShell);
    std::unordered_map<uint32_t, uint32_t> piece_of_shell;
    for (uint32_t f : facets) {
      const uint32_t piece = local_[f], shell = shells.facet_shell[f];
      piece_shell[piece] = shell;
      piece_of_shell.emplace(shell, piece);
    }
    for (uint32_t piece = 0; piece < pieces; ++piece) {
      const uint32_t shell = piece_shell[piece];
      if (shell == mesh::kNoShell || !shells.shells[shell].is_void()) continue;
      auto parent = piece_of_shell.find(shells.shells[shell].parent);
      if (parent != piece_of_shell.end()) groups.Union(piece, parent->second);
    }
  }

  void AssembleSubSlabs(Slab& slab, std::span<const uint32_t> facets, uint32_t pieces,
                        UnionFind& groups, const std::vector<bool>& probable_node) {
    const uint32_t nl = static_cast<uint32_t>(slab.lower.size());
    const uint32_t nu = static_cast<uint32_t>(slab.upper.size());
    std::vector<uint32_t> group_of_root(pieces + nl + nu, UINT32_MAX);
    auto sub_slab_of = [&](uint32_t node) -> SubSlab& {
      uint32_t root = groups.Find(node);
      if (group_of_root[root] == UINT32_MAX) {
        group_of_root[root] = static_cast<uint32_t>(slab.sub_slabs.size());
        slab.sub_slabs.emplace_back();
      }
      return slab.sub_slabs[group_of_root[root]];
    };
    // Contours first, so a sub-slab's shell is that of its first outer contour.
    for (uint32_t i = 0; i < nl; ++i) {
      SubSlab& s = sub_slab_of(pieces + i);
      s.lower_contours.push_back(i);
      s.probable |= probable_node[pieces + i];
      s.max_abs_nz = std::max(s.max_abs_nz, slab.lower[i].max_abs_nz);
      if (s.shell == mesh::kNoShell && slab.lower[i].is_outer()) s.shell = slab.lower[i].shell;
    }
    for (uint32_t j = 0; j < nu; ++j) {
      SubSlab& s = sub_slab_of(pieces + nl + j);
      s.upper_contours.push_back(j);
      s.max_abs_nz = std::max(s.max_abs_nz, slab.upper[j].max_abs_nz);
      if (s.shell == mesh::kNoShell && slab.upper[j].is_outer()) s.shell = slab.upper[j].shell;
    }
    for (uint32_t f : facets) {
      SubSlab& s = sub_slab_of(local_[f]);
      s.facets.push_back(f);
      const double nz = slicer_.abs_nz(f);
      if (nz < kHorizontal) s.max_abs_nz = std::max(s.max_abs_nz, nz);
      if (s.shell == mesh::kNoShell) s.shell = part_.shells.facet_shell[f];
    }
    for (SubSlab& s : slab.sub_slabs) {
      const bool lower = !s.lower_contours.empty(), upper = !s.upper_contours.empty();
      s.kind = lower && upper ? SubSlabKind::kThrough
               : lower        ? SubSlabKind::kFeatureTop
               : upper        ? SubSlabKind::kFeatureBottom
                              : SubSlabKind::kInside;
      s.direction = (s.probable || s.kind == SubSlabKind::kInside) ? SliceDirection::kBoth
                    : s.kind == SubSlabKind::kFeatureBottom        ? SliceDirection::kDown
                                                                   : SliceDirection::kUp;
      s.alpha = AlphaFor(s.max_abs_nz, params_);
    }
  }

  const mesh::PreparedMesh& part_;
  const SlicingParameters& params_;
  const std::vector<uint32_t>& shell_part_;
  PlaneSlicer slicer_;
  std::vector<int64_t> plane_ticks_;  // the slab planes on the height grid, bottom up
  std::vector<double> plane_z_;       // the same in millimetres
  std::vector<double> plane_target_;  // the drawn height of a key height, else the plane's
  std::vector<double> key_heights_;
  std::map<std::pair<uint32_t, uint32_t>, PartOverlap> overlaps_;
  std::vector<size_t> bucket_start_;
  LargeVector<uint32_t> bucket_facets_;
  LargeVector<uint32_t> local_;     // per facet: its index, then its piece, in the current slab
  LargeVector<uint32_t> mark_;      // == stamp_: the facet reaches into the current slab
  LargeVector<uint32_t> upper_of_;  // the upper contour crossing the facet, or UINT32_MAX
  std::vector<uint32_t> piece_of_;
  uint32_t stamp_ = 0;
};

}  // namespace

std::string_view MatchTestName(MatchTest test) {
  switch (test) {
    case MatchTest::kDirect:
      return "direct";
    case MatchTest::kOrientation:
      return "orientation";
    case MatchTest::kMultiplePart:
      return "multiple-part";
    case MatchTest::kProximity:
      return "proximity";
    case MatchTest::kIndirect:
      return "indirect";
    case MatchTest::kVirtual:
      return "virtual";
  }
  return "unknown";
}

std::string_view MatchOutcomeName(MatchOutcome outcome) {
  switch (outcome) {
    case MatchOutcome::kCertain:
      return "certain";
    case MatchOutcome::kProbable:
      return "probable";
    case MatchOutcome::kImpossible:
      return "impossible";
  }
  return "unknown";
}

std::string_view SubSlabKindName(SubSlabKind kind) {
  switch (kind) {
    case SubSlabKind::kThrough:
      return "through";
    case SubSlabKind::kFeatureTop:
      return "feature top";
    case SubSlabKind::kFeatureBottom:
      return "feature bottom";
    case SubSlabKind::kInside:
      return "inside";
  }
  return "unknown";
}

std::string_view SliceDirectionName(SliceDirection direction) {
  switch (direction) {
    case SliceDirection::kUp:
      return "up";
    case SliceDirection::kDown:
      return "down";
    case SliceDirection::kBoth:
      return "both";
  }
  return "unknown";
}

int AlphaFor(double max_abs_nz, const SlicingParameters& params) {
  const double ratio = params.l_max / params.c_max;
  // The epsilon keeps an exact fit (a 45 degree slope at the thesis' C_max) from rounding up.
  int alpha = static_cast<int>(std::ceil(ratio * max_abs_nz - 1e-9));
  const int alpha_max = LayersPerSlab(params, params.l_min);
  alpha = std::clamp(alpha, 1, alpha_max);
  int best = 0, thinnest = 0;
  for (Length t : params.thicknesses) {
    int a = LayersPerSlab(params, t);
    thinnest = std::max(thinnest, a);
    if (a >= alpha && (best == 0 || a < best)) best = a;
  }
  return best != 0 ? best : thinnest;
}

std::vector<int> NestContours(const std::vector<Contour>& contours) {
  std::vector<int> parent(contours.size(), -1);
  for (size_t h = 0; h < contours.size(); ++h) {
    const Contour& hole = contours[h];
    if (hole.is_outer() || !hole.closed || hole.points.empty()) continue;
    double best = INFINITY;
    for (size_t o = 0; o < contours.size(); ++o) {
      const Contour& outer = contours[o];
      if (!outer.is_outer() || outer.area_mm2 >= best || !outer.bounds.Contains(hole.bounds)) {
        continue;
      }
      if (PointInRing(hole.points[0], outer.points)) {
        best = outer.area_mm2;
        parent[h] = static_cast<int>(o);
      }
    }
  }
  return parent;
}

Result<SlabDecomposition> DecomposeIntoSlabs(const mesh::PreparedMesh& part,
                                             const SlicingParameters& params,
                                             const std::vector<uint32_t>& shell_part) {
  FDM_RETURN_IF_ERROR(Validate(params));
  if (part.mesh.facets.empty()) {
    return Status::FailedPrecondition("the build has no facets to slice");
  }
  const mesh::Box3 box = mesh::Bounds(part.mesh);
  FDM_RETURN_IF_ERROR(ValidateForBuildHeight(params, Length::Mm(box.max.z - box.min.z)));
  return Decomposer(part, params, shell_part).Run();
}

}  // namespace fdm::slicer
