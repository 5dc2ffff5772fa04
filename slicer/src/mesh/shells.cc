#include "fdm/mesh/shells.h"
#include "fdm/common/large_vector.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fdm::mesh {
namespace {

// Breadth-first search over neighbour links. Records each facet's shell and whether it must be
// flipped to agree with the shell's first facet; marks shells that cannot agree.
void FindComponents(const Mesh& mesh, const MeshTopology& topo, ShellSet& set,
                    LargeVector<uint8_t>& flip) {
  const uint32_t nf = static_cast<uint32_t>(mesh.facets.size());
  set.facet_shell.assign(nf, kNoShell);
  flip.assign(nf, 0);
  LargeVector<uint32_t> queue;
  for (uint32_t seed = 0; seed < nf; ++seed) {
    if (set.facet_shell[seed] != kNoShell) continue;
    const uint32_t id = static_cast<uint32_t>(set.shells.size());
    set.shells.emplace_back();
    Shell& shell = set.shells.back();
    set.facet_shell[seed] = id;
    queue.assign(1, seed);
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const uint32_t f = queue[qi];
      ++shell.facet_count;
      for (uint32_t k = 0; k < 3; ++k) {
        SideRef n = topo.neighbor(f, k);
        if (!n.valid()) {
          ++shell.open_sides;
          continue;
        }
        const uint32_t g = n.facet();
        // Stored windings agree when both sides start at the same vertex.
        const bool same_direction = mesh.facets[g][n.side()] == mesh.facets[f][k];
        const uint8_t want = flip[f] ^ static_cast<uint8_t>(same_direction);
        if (set.facet_shell[g] == kNoShell) {
          set.facet_shell[g] = id;
          flip[g] = want;
          queue.push_back(g);
        } else if (flip[g] != want) {
          shell.orientable = false;
        }
      }
    }
  }
}

void GroupFacetsByShell(ShellSet& set) {
  const size_t ns = set.shells.size();
  set.shell_offsets.assign(ns + 1, 0);
  for (uint32_t s : set.facet_shell) ++set.shell_offsets[s + 1];
  for (size_t s = 0; s < ns; ++s) set.shell_offsets[s + 1] += set.shell_offsets[s];
  set.facets_by_shell.resize(set.facet_shell.size());
  LargeVector<uint32_t> fill(set.shell_offsets.begin(), set.shell_offsets.end() - 1);
  for (uint32_t f = 0; f < set.facet_shell.size(); ++f) {
    set.facets_by_shell[fill[set.facet_shell[f]]++] = f;
  }
}

void Flip(Mesh& mesh, MeshTopology& topo, uint32_t f) {
  FlipFacet(mesh, f);
  topo.OnFacetFlipped(f);
}

// Area, signed volume (about the shell's first vertex, for precision) and bounds.
void Measure(const Mesh& mesh, const ShellSet& set, uint32_t s, Shell& shell) {
  shell.area_mm2 = 0.0;
  shell.volume_mm3 = 0.0;
  shell.bounds = Box3{};
  auto facets = set.facets_of(s);
  if (facets.empty()) return;
  const Vec3 origin = mesh.corner(facets[0], 0);
  double six_volume = 0.0;
  for (uint32_t f : facets) {
    Vec3 a = mesh.corner(f, 0) - origin, b = mesh.corner(f, 1) - origin,
         c = mesh.corner(f, 2) - origin;
    shell.area_mm2 += 0.5 * Norm(Cross(b - a, c - a));
    six_volume += Dot(a, Cross(b, c));
    for (int k = 0; k < 3; ++k) shell.bounds.Add(mesh.corner(f, k));
  }
  shell.volume_mm3 = six_volume / 6.0;
}

// True when `a` and `b` are coincident copies of one solid (a file that lists a body twice):
// the same facet count, bounds and volume.
bool SameSolid(const Shell& a, const Shell& b) {
  return a.facet_count == b.facet_count && a.bounds.min == b.bounds.min &&
         a.bounds.max == b.bounds.max &&
         std::abs(a.volume_mm3 - b.volume_mm3) <= 1e-9 * std::abs(a.volume_mm3);
}

// Depth of every closed shell: how many other closed shells contain it, found with the winding
// number at points of its surface (facet centroids, trying several where the first lies on
// another shell's surface, as for touching parts). Coincident copies of one solid count once,
// so a void of a solid listed twice is still a void (it lies inside both copies).
void ComputeNesting(const Mesh& mesh, ShellSet& set) {
  std::vector<uint32_t> closed;
  for (uint32_t s = 0; s < set.shells.size(); ++s) {
    if (set.shells[s].closed) closed.push_back(s);
  }
  for (uint32_t s : closed) {
    Shell& inner = set.shells[s];
    auto facets = set.facets_of(s);
    double best_parent_volume = INFINITY;
    std::vector<uint32_t> enclosing;
    for (uint32_t t : closed) {
      const Shell& outer = set.shells[t];
      if (t == s || !outer.bounds.Contains(inner.bounds)) continue;
      if (std::abs(outer.volume_mm3) <= std::abs(inner.volume_mm3)) continue;
      bool inside = false;
      const size_t tries = std::min<size_t>(facets.size(), 7);
      for (size_t i = 0; i < tries; ++i) {
        uint32_t f = facets[i * facets.size() / tries];
        Vec3 centroid = (mesh.corner(f, 0) + mesh.corner(f, 1) + mesh.corner(f, 2)) / 3.0;
        double w = std::abs(WindingNumber(mesh, set, t, centroid));
        if (w > 0.75) inside = true;
        if (w > 0.75 || w < 0.25) break;  // a clear answer
      }
      if (!inside) continue;
      const bool copy = std::any_of(enclosing.begin(), enclosing.end(),
                                    [&](uint32_t e) { return SameSolid(set.shells[e], outer); });
      enclosing.push_back(t);
      if (copy) continue;
      ++inner.depth;
      if (std::abs(outer.volume_mm3) < best_parent_volume) {
        best_parent_volume = std::abs(outer.volume_mm3);
        inner.parent = t;
      }
    }
  }
}

}  // namespace

double WindingNumber(const Mesh& mesh, const ShellSet& shells, uint32_t shell, Vec3 p) {
  // Van Oosterom and Strackee's solid angle of each facet seen from p.
  double total = 0.0;
  for (uint32_t f : shells.facets_of(shell)) {
    Vec3 a = mesh.corner(f, 0) - p, b = mesh.corner(f, 1) - p, c = mesh.corner(f, 2) - p;
    double la = Norm(a), lb = Norm(b), lc = Norm(c);
    double numerator = Dot(a, Cross(b, c));
    double denominator = la * lb * lc + Dot(a, b) * lc + Dot(a, c) * lb + Dot(b, c) * la;
    total += 2.0 * std::atan2(numerator, denominator);
  }
  return total / (4.0 * std::numbers::pi);
}

ShellSet OrientShells(Mesh& mesh, MeshTopology& topology) {
  ShellSet set;
  LargeVector<uint8_t> flip;
  FindComponents(mesh, topology, set, flip);
  GroupFacetsByShell(set);

  for (uint32_t s = 0; s < set.shells.size(); ++s) {
    Shell& shell = set.shells[s];
    if (!shell.orientable) continue;  // no winding would be consistent: leave the file's
    auto facets = set.facets_of(s);
    uint32_t to_flip = 0;
    for (uint32_t f : facets) to_flip += flip[f];
    // Keep the majority's winding: flip the smaller group.
    const uint8_t flip_value = 2 * to_flip <= facets.size() ? 1 : 0;
    for (uint32_t f : facets) {
      if (flip[f] == flip_value) Flip(mesh, topology, f);
    }
    shell.facets_flipped = flip_value ? to_flip : shell.facet_count - to_flip;
    shell.closed = shell.open_sides == 0;
  }
  for (uint32_t s = 0; s < set.shells.size(); ++s) Measure(mesh, set, s, set.shells[s]);
  ComputeNesting(mesh, set);

  for (uint32_t s = 0; s < set.shells.size(); ++s) {
    Shell& shell = set.shells[s];
    if (!shell.closed) continue;
    const bool want_positive = shell.depth % 2 == 0;
    if ((shell.volume_mm3 > 0.0) == want_positive) continue;
    for (uint32_t f : set.facets_of(s)) Flip(mesh, topology, f);
    shell.volume_mm3 = -shell.volume_mm3;
    shell.reversed = true;
  }
  return set;
}

}  // namespace fdm::mesh
