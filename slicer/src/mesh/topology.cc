#include "fdm/mesh/topology.h"
#include "fdm/common/large_vector.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace fdm::mesh {
namespace {

// The bucket entry of a facet side: its upper vertex, with the top bit set when the side runs
// from the upper vertex down to the lower one.
constexpr uint32_t kBackward = 1u << 31;
constexpr uint32_t kVertexMask = kBackward - 1;

// Sorts the short range [first, last) of (hi, side) pairs by hi; most ranges hold about six.
void SortByHi(std::pair<uint32_t, SideRef>* first, std::pair<uint32_t, SideRef>* last) {
  auto less = [](const auto& a, const auto& b) {
    return (a.first & kVertexMask) < (b.first & kVertexMask);
  };
  if (last - first > 16) {
    std::sort(first, last, less);
    return;
  }
  for (auto* i = first + 1; i < last; ++i) {
    auto item = *i;
    auto* j = i;
    for (; j > first && less(item, *(j - 1)); --j) *j = *(j - 1);
    *j = item;
  }
}

// True when two of the sides in [first, last) run the same way along the edge.
bool HasSameDirectionPair(const std::pair<uint32_t, SideRef>* first,
                          const std::pair<uint32_t, SideRef>* last) {
  int forward = 0, backward = 0;
  for (auto* s = first; s < last; ++s) ++((s->first & kBackward) ? backward : forward);
  return forward > 1 || backward > 1;
}

}  // namespace

MeshTopology MeshTopology::Build(const Mesh& mesh) {
  MeshTopology t;
  const uint32_t nf = static_cast<uint32_t>(mesh.facets.size());
  const uint32_t nv = static_cast<uint32_t>(mesh.vertices.size());
  assert(nf < (1u << 30));
  assert(nv < kBackward);

  // Bucket every facet side by its lower vertex (a counting sort), then sort each small bucket
  // by the upper vertex: equal neighbours in a bucket are the sides of one edge.
  LargeVector<uint32_t> start(size_t{nv} + 1, 0);
  for (const Facet& f : mesh.facets) {
    for (int k = 0; k < 3; ++k) ++start[std::min(f[k], f[(k + 1) % 3]) + 1];
  }
  for (uint32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  LargeVector<std::pair<uint32_t, SideRef>> sides(size_t{nf} * 3);
  {
    LargeVector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t f = 0; f < nf; ++f) {
      const Facet& fc = mesh.facets[f];
      for (uint32_t k = 0; k < 3; ++k) {
        uint32_t a = fc[k], b = fc[(k + 1) % 3];
        sides[fill[std::min(a, b)]++] = {a < b ? b : a | kBackward, SideRef(f, k)};
      }
    }
  }

  t.facet_edges_.resize(nf);
  t.neighbors_.assign(nf, {SideRef::None(), SideRef::None(), SideRef::None()});
  t.edge_sides_.resize(sides.size());
  t.edges_.reserve(sides.size() / 2 + 1);
  t.edge_offsets_.reserve(sides.size() / 2 + 2);
  for (uint32_t lo = 0; lo < nv; ++lo) {
    auto* first = sides.data() + start[lo];
    auto* last = sides.data() + start[lo + 1];
    SortByHi(first, last);
    for (auto* run = first; run < last;) {
      auto* end = run;
      const uint32_t hi = run->first & kVertexMask;
      while (end < last && (end->first & kVertexMask) == hi) ++end;
      const uint32_t e = static_cast<uint32_t>(t.edges_.size());
      const uint32_t offset = static_cast<uint32_t>(run - sides.data());
      t.edges_.push_back({lo, hi});
      t.edge_offsets_.push_back(offset);
      for (auto* s = run; s < end; ++s) {
        t.edge_sides_[static_cast<size_t>(s - sides.data())] = s->second;
        t.facet_edges_[s->second.facet()][s->second.side()] = e;
      }
      const size_t count = static_cast<size_t>(end - run);
      if (count > 1 && HasSameDirectionPair(run, end)) t.same_direction_edges_.push_back(e);
      if (count == 1) {
        t.open_edges_.push_back(e);
      } else if (count == 2) {
        t.Link(run[0].second, run[1].second);
      } else {
        t.nonmanifold_edges_.push_back(e);
      }
      run = end;
    }
  }
  t.edge_offsets_.push_back(static_cast<uint32_t>(sides.size()));
  sides = {};
  for (uint32_t e : t.nonmanifold_edges_) t.PairNonManifold(mesh, e);
  return t;
}

std::vector<uint32_t> FindDuplicateFacets(const Mesh& mesh, const MeshTopology& topology) {
  // A duplicate shares all its edges with its original, running the same way along each, so
  // only edges with a same-direction pair need looking at.
  auto starts_at = [&](SideRef s) { return mesh.facets[s.facet()][s.side()]; };
  auto same_cycle = [&](uint32_t f, uint32_t g) {
    const Facet &a = mesh.facets[f], &b = mesh.facets[g];
    for (int r = 0; r < 3; ++r) {
      if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3]) return true;
    }
    return false;
  };
  std::vector<uint32_t> duplicates;
  for (uint32_t e : topology.same_direction_edges()) {
    auto sides = topology.edge_sides(e);
    for (size_t i = 0; i < sides.size(); ++i) {
      for (size_t j = i + 1; j < sides.size(); ++j) {
        if (starts_at(sides[i]) != starts_at(sides[j])) continue;
        if (!same_cycle(sides[i].facet(), sides[j].facet())) continue;
        // Only a surplus copy is dropped: one whose every edge has an odd number of sides, so
        // the edge is left paired. Two solids that each need the face (overlapping parts
        // sharing it) keep both copies.
        const uint32_t dup = std::max(sides[i].facet(), sides[j].facet());
        bool surplus = true;
        for (uint32_t k = 0; k < 3; ++k) {
          surplus &= topology.edge_facet_count(topology.facet_edge(dup, k)) % 2 == 1;
        }
        if (surplus) duplicates.push_back(dup);
      }
    }
  }
  std::sort(duplicates.begin(), duplicates.end());
  duplicates.erase(std::unique(duplicates.begin(), duplicates.end()), duplicates.end());
  return duplicates;
}

void MeshTopology::Link(SideRef a, SideRef b) {
  neighbors_[a.facet()][a.side()] = b;
  neighbors_[b.facet()][b.side()] = a;
}

// Pairs the facets around a non-manifold edge. Looking down the edge from v0 to v1, each facet
// is a half-plane at some angle. A facet that runs v0 -> v1 has its material clockwise of it, so
// its partner is the next facet clockwise, which must run v1 -> v0. Facets at the same angle
// (two solids sharing a face) are ordered so that neither pairs with the other.
void MeshTopology::PairNonManifold(const Mesh& mesh, uint32_t e) {
  const Vec3 a = mesh.vertices[edges_[e].v0];
  const Vec3 d = Normalized(mesh.vertices[edges_[e].v1] - a);
  Vec3 helper = std::abs(d.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  Vec3 e1 = Normalized(Cross(helper, d));
  Vec3 e2 = Cross(d, e1);

  struct Around {
    double angle;
    bool forward;  // the side runs v0 -> v1
    SideRef side;
  };
  std::vector<Around> around;
  for (SideRef s : edge_sides(e)) {
    const Facet& f = mesh.facets[s.facet()];
    Vec3 third = mesh.vertices[f[(s.side() + 2) % 3]] - a;
    Vec3 u = third - d * Dot(third, d);
    around.push_back({std::atan2(Dot(u, e2), Dot(u, e1)), f[s.side()] == edges_[e].v0, s});
  }
  std::sort(around.begin(), around.end(), [](const Around& x, const Around& y) {
    if (x.angle != y.angle) return x.angle < y.angle;
    if (x.forward != y.forward) return x.forward;
    return x.side.facet() < y.side.facet();
  });
  const size_t n = around.size();
  auto prev = [n](size_t i) { return (i + n - 1) % n; };
  std::vector<bool> paired(n, false);
  for (size_t i = 0; i < n; ++i) {
    if (!around[i].forward) continue;
    // Copies of this facet lying at the same angle (coincident solids) come before it in the
    // order; `rank` counts them. The run of facets just clockwise, which must run the other
    // way, holds the copies of the partner, ordered by facet index as these are: the copy of
    // the same rank is the partner (copies of a solid are listed in one order, so each copy
    // pairs within itself), else the first one left unpaired.
    size_t j = prev(i), rank = 0;
    for (; j != i && around[j].forward && around[j].angle == around[i].angle; j = prev(j)) ++rank;
    if (j == i || around[j].forward) continue;
    const double run_angle = around[j].angle;
    std::vector<size_t> run;  // ascending facet index
    for (; j != i && !around[j].forward && around[j].angle == run_angle; j = prev(j)) {
      run.insert(run.begin(), j);
    }
    size_t partner = n;
    if (rank < run.size() && !paired[run[rank]]) partner = run[rank];
    for (size_t k = run.size(); partner == n && k-- > 0;) {
      if (!paired[run[k]]) partner = run[k];
    }
    if (partner == n) continue;
    Link(around[i].side, around[partner].side);
    paired[i] = paired[partner] = true;
  }
  for (size_t i = 0; i < n; ++i) unpaired_sides_ += !paired[i];
}

void MeshTopology::OnFacetFlipped(uint32_t f) {
  // Corners (c0, c1, c2) become (c0, c2, c1): old side 0 (c0c1) is new side 2, old side 2 (c2c0)
  // is new side 0, side 1 stays. The three sides lie on three different edges.
  auto remap = [](uint32_t side) { return side == 1 ? 1u : 2u - side; };
  for (uint32_t k = 0; k < 3; ++k) {
    uint32_t e = facet_edges_[f][k];
    for (uint32_t i = edge_offsets_[e]; i < edge_offsets_[e + 1]; ++i) {
      if (edge_sides_[i] == SideRef(f, k)) edge_sides_[i] = SideRef(f, remap(k));
    }
    SideRef n = neighbors_[f][k];
    if (n.valid()) neighbors_[n.facet()][n.side()] = SideRef(f, remap(k));
  }
  std::swap(facet_edges_[f][0], facet_edges_[f][2]);
  std::swap(neighbors_[f][0], neighbors_[f][2]);
}

}  // namespace fdm::mesh
