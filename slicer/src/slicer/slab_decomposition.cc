#include "fdm/slicer/slab_decomposition.h"

#include <clipper.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace fdm::slicer {
namespace {

constexpr double kHorizontal = 1.0 - 1e-6;  // |n_z| above this: a horizontal facet
constexpr double kClipperScale = 1e6;       // Clipper works in integers: nanometres

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  uint32_t Find(uint32_t a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  void Union(uint32_t a, uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<uint32_t> parent_;
};

ClipperLib::Path ToClipper(const Contour& c) {
  ClipperLib::Path path;
  path.reserve(c.points.size());
  for (const Point2& p : c.points) {
    path.push_back({static_cast<ClipperLib::cInt>(std::llround(p.x * kClipperScale)),
                    static_cast<ClipperLib::cInt>(std::llround(p.y * kClipperScale))});
  }
  return path;
}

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
  Decomposer(const mesh::PreparedMesh& part, const SlicingParameters& params)
      : part_(part), params_(params), slicer_(part) {
    const size_t nf = part.mesh.facets.size();
    local_.assign(nf, 0);
    mark_.assign(nf, 0);
    upper_of_.assign(nf, 0);
  }

  Result<SlabDecomposition> Run() {
    SlabDecomposition out;
    out.params = params_;
    const mesh::Box3 box = mesh::Bounds(part_.mesh);
    const double l = params_.l_max.mm();
    out.z0_mm = box.min.z;
    const double height = box.max.z - box.min.z;
    const size_t n = std::max<size_t>(1, static_cast<size_t>(std::ceil(height / l - 1e-9)));
    BucketFacets(out.z0_mm, l, n);
    out.slabs.resize(n);
    for (size_t s = 0; s < n; ++s) {
      Slab& slab = out.slabs[s];
      slab.z_lo_mm = out.z0_mm + static_cast<double>(s) * l;
      slab.z_hi_mm = out.z0_mm + static_cast<double>(s + 1) * l;
      DecomposeSlab(slab, Bucket(s));
      for (const Contour& c : slab.lower) out.open_contours += !c.closed;
      for (const Contour& c : slab.upper) out.open_contours += !c.closed;
    }
    return out;
  }

 private:
  std::span<const uint32_t> Bucket(size_t s) const {
    return {bucket_facets_.data() + bucket_start_[s], bucket_start_[s + 1] - bucket_start_[s]};
  }

  // Lists, for every slab, the facets that reach into its open interval (z_lo, z_hi).
  void BucketFacets(double z0, double l, size_t n) {
    const uint32_t nf = static_cast<uint32_t>(part_.mesh.facets.size());
    auto range = [&](uint32_t f, size_t& lo, size_t& hi) {
      auto slab_of = [&](double z) {
        double s = std::floor((z - z0) / l);
        return static_cast<size_t>(std::clamp(s, 0.0, static_cast<double>(n - 1)));
      };
      lo = slab_of(slicer_.z_min(f));
      hi = slab_of(slicer_.z_max(f));
    };
    auto inside = [&](uint32_t f, size_t s) {
      double lo = z0 + static_cast<double>(s) * l, hi = z0 + static_cast<double>(s + 1) * l;
      return slicer_.z_max(f) > lo && slicer_.z_min(f) < hi;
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
    if (lo.shell != up.shell) return verdict(MatchTest::kMultiplePart, MatchOutcome::kImpossible);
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
    AssembleSubSlabs(slab, facets, pieces, groups, probable_node);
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
  PlaneSlicer slicer_;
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
                                             const SlicingParameters& params) {
  FDM_RETURN_IF_ERROR(Validate(params));
  if (part.mesh.facets.empty()) {
    return Status::FailedPrecondition("the build has no facets to slice");
  }
  const mesh::Box3 box = mesh::Bounds(part.mesh);
  FDM_RETURN_IF_ERROR(ValidateForBuildHeight(params, Length::Mm(box.max.z - box.min.z)));
  return Decomposer(part, params).Run();
}

}  // namespace fdm::slicer
