#include "fdm/mesh/weld.h"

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

// Exact welding with an open-addressing table of vertex indices; grows at half load.
class PointIndex {
 public:
  explicit PointIndex(size_t expected) {
    size_t cap = 16;
    while (cap < 2 * expected) cap <<= 1;
    slots_.assign(cap, kEmpty);
  }

  // Returns the index of `p` in `vertices`, appending it when new.
  uint32_t Insert(const Vec3& p, std::vector<Vec3>& vertices) {
    if (2 * (vertices.size() + 1) > slots_.size()) Grow(vertices);
    size_t mask = slots_.size() - 1;
    for (size_t i = HashPoint(p) & mask;; i = (i + 1) & mask) {
      uint32_t v = slots_[i];
      if (v == kEmpty) {
        slots_[i] = static_cast<uint32_t>(vertices.size());
        vertices.push_back(p);
        return slots_[i];
      }
      if (SamePoint(vertices[v], p)) return v;
    }
  }

 private:
  void Grow(const std::vector<Vec3>& vertices) {
    std::vector<uint32_t> old(slots_.size() * 2, kEmpty);
    old.swap(slots_);
    size_t mask = slots_.size() - 1;
    for (uint32_t v : old) {
      if (v == kEmpty) continue;
      size_t i = HashPoint(vertices[v]) & mask;
      while (slots_[i] != kEmpty) i = (i + 1) & mask;
      slots_[i] = v;
    }
  }

  std::vector<uint32_t> slots_;
};

uint32_t Find(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

// Merges vertices within `tol` of each other (union-find over a grid of cells of size `tol`).
// Returns, for every vertex, the vertex it merges into (the lowest index of its group).
std::vector<uint32_t> MergeWithinTolerance(const std::vector<Vec3>& vertices, double tol) {
  const uint32_t n = static_cast<uint32_t>(vertices.size());
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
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
            uint32_t a = Find(parent, v), b = Find(parent, w);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
          }
        }
      }
    }
  }
  for (uint32_t v = 0; v < n; ++v) parent[v] = Find(parent, v);
  return parent;
}

// The facet rotated so that its smallest index comes first (cyclic order kept).
Facet Canonical(const Facet& f) {
  int k = 0;
  if (f[1] < f[k]) k = 1;
  if (f[2] < f[k]) k = 2;
  return {f[k], f[(k + 1) % 3], f[(k + 2) % 3]};
}

uint64_t HashFacet(const Facet& f) {
  return Mix((uint64_t{f[0]} << 32 | f[1]) ^ (uint64_t{f[2]} * 0x9e3779b97f4a7c15ULL));
}

// Removes facets equal to an earlier one (same vertices, same cyclic order). Returns the count.
uint64_t RemoveDuplicateFacets(std::vector<Facet>& facets) {
  size_t cap = 16;
  while (cap < 2 * facets.size()) cap <<= 1;
  std::vector<uint32_t> slots(cap, kEmpty);
  const size_t mask = cap - 1;
  size_t out = 0;
  for (size_t f = 0; f < facets.size(); ++f) {
    Facet key = Canonical(facets[f]);
    bool duplicate = false;
    size_t i = HashFacet(key) & mask;
    for (; slots[i] != kEmpty; i = (i + 1) & mask) {
      if (Canonical(facets[slots[i]]) == key) {
        duplicate = true;
        break;
      }
    }
    if (duplicate) continue;
    facets[out] = facets[f];
    slots[i] = static_cast<uint32_t>(out);
    ++out;
  }
  uint64_t removed = facets.size() - out;
  facets.resize(out);
  return removed;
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
  std::vector<uint32_t> remap(mesh.vertices.size(), kEmpty);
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

Result<Mesh> WeldSoup(const TriangleSoup& soup, const WeldOptions& options, WeldReport* report) {
  if (!std::isfinite(options.tolerance_mm) || options.tolerance_mm < 0.0) {
    return Status::InvalidArgument("weld tolerance must be a finite length >= 0 mm, not " +
                                   std::to_string(options.tolerance_mm));
  }
  if (soup.corners.size() >= kEmpty) {
    return Status::OutOfRange("mesh has " + std::to_string(soup.facet_count()) +
                              " facets; at most " + std::to_string(kEmpty / 3) + " are supported");
  }
  WeldReport r;
  r.facets_in = soup.facet_count();
  r.corners_in = soup.corners.size();

  Mesh mesh;
  mesh.vertices.reserve(soup.facet_count() / 2 + 8);
  mesh.facets.resize(soup.facet_count());
  {
    PointIndex index(soup.facet_count() / 2 + 8);
    for (size_t f = 0; f < mesh.facets.size(); ++f) {
      for (int k = 0; k < 3; ++k) {
        mesh.facets[f][k] = index.Insert(soup.corners[3 * f + k], mesh.vertices);
      }
    }
  }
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
  r.duplicate_facets_removed = RemoveDuplicateFacets(mesh.facets);
  for (const Facet& f : mesh.facets) r.zero_area_facets += ZeroArea(mesh, f);
  CompactVertices(mesh);
  mesh.vertices.shrink_to_fit();

  r.vertices_out = mesh.vertices.size();
  r.facets_out = mesh.facets.size();
  if (report) *report = r;
  return mesh;
}

}  // namespace fdm::mesh
