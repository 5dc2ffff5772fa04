#include "fdm/mesh/topology.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace fdm::mesh {
namespace {

// Sorts the short range [first, last) of (hi, side) pairs by hi; most ranges hold about six.
void SortByHi(std::pair<uint32_t, SideRef>* first, std::pair<uint32_t, SideRef>* last) {
  if (last - first > 16) {
    std::sort(first, last, [](const auto& a, const auto& b) { return a.first < b.first; });
    return;
  }
  for (auto* i = first + 1; i < last; ++i) {
    auto item = *i;
    auto* j = i;
    for (; j > first && (j - 1)->first > item.first; --j) *j = *(j - 1);
    *j = item;
  }
}

}  // namespace

MeshTopology MeshTopology::Build(const Mesh& mesh) {
  MeshTopology t;
  const uint32_t nf = static_cast<uint32_t>(mesh.facets.size());
  const uint32_t nv = static_cast<uint32_t>(mesh.vertices.size());
  assert(nf < (1u << 30));

  // Bucket every facet side by its lower vertex (a counting sort), then sort each small bucket
  // by the upper vertex: equal neighbours in a bucket are the sides of one edge.
  std::vector<uint32_t> start(size_t{nv} + 1, 0);
  for (const Facet& f : mesh.facets) {
    for (int k = 0; k < 3; ++k) ++start[std::min(f[k], f[(k + 1) % 3]) + 1];
  }
  for (uint32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<std::pair<uint32_t, SideRef>> sides(size_t{nf} * 3);
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t f = 0; f < nf; ++f) {
      const Facet& fc = mesh.facets[f];
      for (uint32_t k = 0; k < 3; ++k) {
        uint32_t a = fc[k], b = fc[(k + 1) % 3];
        sides[fill[std::min(a, b)]++] = {std::max(a, b), SideRef(f, k)};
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
      while (end < last && end->first == run->first) ++end;
      const uint32_t e = static_cast<uint32_t>(t.edges_.size());
      const uint32_t offset = static_cast<uint32_t>(run - sides.data());
      t.edges_.push_back({lo, run->first});
      t.edge_offsets_.push_back(offset);
      for (auto* s = run; s < end; ++s) {
        t.edge_sides_[static_cast<size_t>(s - sides.data())] = s->second;
        t.facet_edges_[s->second.facet()][s->second.side()] = e;
      }
      const size_t count = static_cast<size_t>(end - run);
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
    return x.forward && !y.forward;
  });
  const size_t n = around.size();
  std::vector<bool> paired(n, false);
  for (size_t i = 0; i < n; ++i) {
    if (!around[i].forward) continue;
    size_t prev = (i + n - 1) % n;  // the next facet clockwise
    if (around[prev].forward || paired[prev]) continue;
    Link(around[i].side, around[prev].side);
    paired[i] = paired[prev] = true;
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
