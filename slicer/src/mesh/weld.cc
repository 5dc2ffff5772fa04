#include "fdm/mesh/weld.h"
#include "fdm/common/large_vector.h"
#include "fdm/common/union_find.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <numeric>
#include <string>
#include <tuple>

namespace fdm::mesh {
namespace {

constexpr uint32_t kEmpty = UINT32_MAX;
constexpr uint64_t kMaxFacets = (1u << 30) - 1;  // SideRef packs facet indices in 30 bits

uint64_t Mix(uint64_t h) {  // the finaliser of MurmurHash3
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

uint64_t Bits(double d) {
  if (d == 0.0) d = 0.0;  // -0 and +0 are one point
  return std::bit_cast<uint64_t>(d);
}

uint64_t HashPoint(const Vec3& p) {
  return Mix(Bits(p.x) * 0x9e3779b97f4a7c15ULL ^ Bits(p.y) * 0xc2b2ae3d27d4eb4fULL ^
             Bits(p.z) * 0x165667b19e3779f9ULL);
}

bool SamePoint(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

// Merges vertices within `tol` of each other (union-find over a grid of cells of size `tol`).
// Returns, for every vertex, the vertex it merges into (the lowest index of its group).
std::vector<uint32_t> MergeWithinTolerance(const LargeVector<Vec3>& vertices, double tol) {
  const uint32_t n = static_cast<uint32_t>(vertices.size());
  UnionFind groups(n);
  using Cell = std::tuple<int64_t, int64_t, int64_t>;
  auto cell_of = [tol](const Vec3& p) {
    return Cell{static_cast<int64_t>(std::floor(p.x / tol)),
                static_cast<int64_t>(std::floor(p.y / tol)),
                static_cast<int64_t>(std::floor(p.z / tol))};
  };
  std::vector<std::pair<Cell, uint32_t>> cells(n);
  for (uint32_t v = 0; v < n; ++v) cells[v] = {cell_of(vertices[v]), v};
  std::sort(cells.begin(), cells.end());
  const double tol2 = tol * tol;
  for (uint32_t v = 0; v < n; ++v) {
    auto [cx, cy, cz] = cell_of(vertices[v]);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        for (int64_t dz = -1; dz <= 1; ++dz) {
          Cell c{cx + dx, cy + dy, cz + dz};
          auto lo = std::lower_bound(cells.begin(), cells.end(), std::make_pair(c, 0u));
          for (auto it = lo; it != cells.end() && it->first == c; ++it) {
            uint32_t w = it->second;
            if (w <= v) continue;
            Vec3 d = vertices[w] - vertices[v];
            if (Dot(d, d) > tol2) continue;
            groups.Union(v, w);
          }
        }
      }
    }
  }
  return std::move(groups).Representatives();
}

bool ZeroArea(const Mesh& mesh, const Facet& f) {
  Vec3 a = mesh.vertices[f[0]];
  Vec3 e1 = mesh.vertices[f[1]] - a;
  Vec3 e2 = mesh.vertices[f[2]] - a;
  double scale = Norm(e1) * Norm(e2);
  return Norm(Cross(e1, e2)) <= 1e-12 * scale;
}

// Drops vertices no facet uses and renumbers the rest, keeping their order.
void CompactVertices(Mesh& mesh) {
  LargeVector<uint32_t> remap(mesh.vertices.size(), kEmpty);
  for (const Facet& f : mesh.facets) {
    for (uint32_t v : f) remap[v] = 0;
  }
  uint32_t next = 0;
  for (uint32_t v = 0; v < remap.size(); ++v) {
    if (remap[v] == kEmpty) continue;
    remap[v] = next;
    mesh.vertices[next++] = mesh.vertices[v];
  }
  mesh.vertices.resize(next);
  for (Facet& f : mesh.facets) {
    for (uint32_t& v : f) v = remap[v];
  }
}

}  // namespace

// Exact welding with an open-addressing table of vertex indices; grows at half load.
class Welder::PointIndex {
 public:
  explicit PointIndex(size_t expected) {
    size_t cap = 16;
    while (cap < 2 * expected) cap <<= 1;
    slots_.assign(cap, kEmpty);
  }

  // Returns the index of `p` in `vertices`, appending it when new.
  uint32_t Insert(const Vec3& p, LargeVector<Vec3>& vertices) {
    const uint64_t h = HashPoint(p);
    // Files list neighbouring facets near each other, so a point seen recently is likely to
    // come again soon: a small cache of recent points answers most lookups from L1/L2.
    RecentEntry& recent = recent_[h >> (64 - kRecentBits)];
    if (recent.tag == static_cast<uint32_t>(h) && recent.index < vertices.size() &&
        SamePoint(vertices[recent.index], p)) {
      return recent.index;
    }
    if (2 * (vertices.size() + 1) > slots_.size()) Grow(vertices);
    const size_t mask = slots_.size() - 1;
    for (size_t i = h & mask;; i = (i + 1) & mask) {
      uint32_t v = slots_[i];
      if (v == kEmpty) {
        v = static_cast<uint32_t>(vertices.size());
        slots_[i] = v;
        vertices.push_back(p);
      } else if (!SamePoint(vertices[v], p)) {
        continue;
      }
      recent = {static_cast<uint32_t>(h), v};
      return v;
    }
  }

 private:
  void Grow(const LargeVector<Vec3>& vertices) {
    LargeVector<uint32_t> old(slots_.size() * 2, kEmpty);
    old.swap(slots_);
    size_t mask = slots_.size() - 1;
    for (uint32_t v : old) {
      if (v == kEmpty) continue;
      size_t i = HashPoint(vertices[v]) & mask;
      while (slots_[i] != kEmpty) i = (i + 1) & mask;
      slots_[i] = v;
    }
  }

  static constexpr int kRecentBits = 12;
  struct RecentEntry {
    uint32_t tag = 0;
    uint32_t index = kEmpty;
  };
  LargeVector<uint32_t> slots_;
  std::vector<RecentEntry> recent_ = std::vector<RecentEntry>(size_t{1} << kRecentBits);
};

Welder::Welder(uint64_t expected_facets) { Reserve(expected_facets); }

Welder::~Welder() = default;

void Welder::Reserve(uint64_t facets) {
  if (facets >= kEmpty / 3) return;  // Finish reports the overflow
  mesh_.facets.reserve(facets);
  mesh_.vertices.reserve(facets / 2 + 8);
  if (!index_ || mesh_.vertices.empty()) index_ = std::make_unique<PointIndex>(facets / 2 + 8);
}

uint32_t Welder::Insert(const Vec3& p) {
  if (!index_) index_ = std::make_unique<PointIndex>(1024);
  return index_->Insert(p, mesh_.vertices);
}

void Welder::AddFacet(const Vec3& a, const Vec3& b, const Vec3& c) {
  ++facets_in_;
  if (mesh_.facets.size() >= kMaxFacets) return;  // Finish reports the overflow
  mesh_.facets.push_back({Insert(a), Insert(b), Insert(c)});
}

Result<Mesh> Welder::Finish(const WeldOptions& options, WeldReport* report) {
  index_.reset();
  Mesh mesh = std::move(mesh_);
  mesh_ = Mesh{};
  const uint64_t facets_in = facets_in_;
  facets_in_ = 0;
  if (!std::isfinite(options.tolerance_mm) || options.tolerance_mm < 0.0) {
    return Status::InvalidArgument("weld tolerance must be a finite length >= 0 mm, not " +
                                   std::to_string(options.tolerance_mm));
  }
  if (facets_in > kMaxFacets) {
    return Status::OutOfRange("mesh has " + std::to_string(facets_in) + " facets; at most " +
                              std::to_string(kMaxFacets) + " are supported");
  }
  WeldReport r;
  r.facets_in = facets_in;
  r.corners_in = facets_in * 3;
  r.vertices_exact = mesh.vertices.size();

  if (options.tolerance_mm > 0.0) {
    std::vector<uint32_t> into = MergeWithinTolerance(mesh.vertices, options.tolerance_mm);
    for (uint32_t v = 0; v < into.size(); ++v) r.vertices_merged_by_tolerance += into[v] != v;
    for (Facet& f : mesh.facets) {
      for (uint32_t& v : f) v = into[v];
    }
  }

  size_t out = 0;
  for (const Facet& f : mesh.facets) {
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) {
      ++r.degenerate_facets_removed;
      continue;
    }
    mesh.facets[out++] = f;
  }
  mesh.facets.resize(out);
  for (const Facet& f : mesh.facets) r.zero_area_facets += ZeroArea(mesh, f);
  if (r.degenerate_facets_removed + r.vertices_merged_by_tolerance > 0) {
    CompactVertices(mesh);
  }
  mesh.vertices.shrink_to_fit();

  r.vertices_out = mesh.vertices.size();
  r.facets_out = mesh.facets.size();
  if (report) *report = r;
  return mesh;
}

Result<Mesh> WeldSoup(const TriangleSoup& soup, const WeldOptions& options, WeldReport* report) {
  Welder welder(soup.facet_count());
  for (size_t i = 0; i + 2 < soup.corners.size(); i += 3) {
    welder.AddFacet(soup.corners[i], soup.corners[i + 1], soup.corners[i + 2]);
  }
  return welder.Finish(options, report);
}

}  // namespace fdm::mesh
