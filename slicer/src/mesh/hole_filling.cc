#include "fdm/mesh/hole_filling.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

namespace fdm::mesh {
namespace {

constexpr size_t kMaxEarClippingVertices = 4096;  // beyond this, ear clipping's O(n^2) is slow

struct Point2 {
  double x, y;
};

double Cross2(Point2 o, Point2 a, Point2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

bool InTriangle(Point2 p, Point2 a, Point2 b, Point2 c) {
  return Cross2(a, b, p) >= 0 && Cross2(b, c, p) >= 0 && Cross2(c, a, p) >= 0;
}

Vec3 NewellNormal(const Mesh& mesh, const std::vector<uint32_t>& loop) {
  Vec3 n;
  for (size_t i = 0; i < loop.size(); ++i) {
    Vec3 p = mesh.vertices[loop[i]], q = mesh.vertices[loop[(i + 1) % loop.size()]];
    n.x += (p.y - q.y) * (p.z + q.z);
    n.y += (p.z - q.z) * (p.x + q.x);
    n.z += (p.x - q.x) * (p.y + q.y);
  }
  return n;
}

// Ear clipping of the loop projected on the plane normal to `normal`. Appends triangles in the
// loop's order; returns false (appending nothing) when no ear can be found.
bool EarClip(const Mesh& mesh, const std::vector<uint32_t>& loop, Vec3 normal,
             LargeVector<Facet>& out) {
  const Vec3 n = Normalized(normal);
  Vec3 helper = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 u = Normalized(Cross(helper, n));
  const Vec3 v = Cross(n, u);
  std::vector<Point2> pts(loop.size());
  for (size_t i = 0; i < loop.size(); ++i) {
    Vec3 p = mesh.vertices[loop[i]];
    pts[i] = {Dot(p, u), Dot(p, v)};
  }
  std::vector<size_t> idx(loop.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::vector<Facet> tris;
  while (idx.size() > 3) {
    bool clipped = false;
    for (size_t i = 0; i < idx.size() && !clipped; ++i) {
      size_t a = idx[(i + idx.size() - 1) % idx.size()], b = idx[i], c = idx[(i + 1) % idx.size()];
      if (Cross2(pts[a], pts[b], pts[c]) <= 0) continue;  // reflex or flat
      bool blocked = false;
      for (size_t j : idx) {
        if (j == a || j == b || j == c) continue;
        if (InTriangle(pts[j], pts[a], pts[b], pts[c])) {
          blocked = true;
          break;
        }
      }
      if (blocked) continue;
      tris.push_back({loop[a], loop[b], loop[c]});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) return false;
  }
  tris.push_back({loop[idx[0]], loop[idx[1]], loop[idx[2]]});
  out.insert(out.end(), tris.begin(), tris.end());
  return true;
}

class HoleFiller {
 public:
  HoleFiller(Mesh& mesh, const MeshTopology& topo, const ShellSet& shells,
             const HoleFillOptions& options)
      : mesh_(mesh), topo_(topo), shells_(shells), options_(options) {}

  HoleFillReport Run() {
    for (uint32_t e : topo_.open_edges()) {
      SideRef s = topo_.edge_sides(e)[0];
      if (!ending_at_.emplace(To(s), s).second) pinched_.insert(To(s));
    }
    for (uint32_t e : topo_.open_edges()) {
      SideRef s = topo_.edge_sides(e)[0];
      if (!visited_.contains(Key(s))) TraceAndFill(s);
    }
    return std::move(report_);
  }

 private:
  static uint32_t Key(SideRef s) { return s.facet() * 3 + s.side(); }
  uint32_t From(SideRef s) const { return mesh_.facets[s.facet()][s.side()]; }
  uint32_t To(SideRef s) const { return mesh_.facets[s.facet()][(s.side() + 1) % 3]; }

  // Follows the loop of open sides through `start` in filling order (against the facets'
  // winding) and fills it when it is simple.
  void TraceAndFill(SideRef start) {
    HoleRecord rec;
    rec.shell = shells_.facet_shell[start.facet()];
    std::vector<uint32_t> loop{To(start)};
    SideRef side = start;
    bool simple = true, closed = false;
    for (;;) {
      visited_.insert(Key(side));
      uint32_t w = From(side);
      if (w == loop[0]) {
        closed = true;
        break;
      }
      loop.push_back(w);
      if (pinched_.contains(w)) simple = false;
      auto it = ending_at_.find(w);
      if (it == ending_at_.end() || visited_.contains(Key(it->second))) break;
      side = it->second;
    }
    rec.edges = static_cast<uint32_t>(loop.size());
    for (uint32_t v : loop) rec.centroid = rec.centroid + mesh_.vertices[v];
    rec.centroid = rec.centroid / static_cast<double>(loop.size());

    if (!closed || !simple || pinched_.contains(loop[0])) {
      rec.reason = "open edges meet at a vertex shared by several holes (not a simple hole)";
    } else if (options_.max_edges != 0 && loop.size() > options_.max_edges) {
      rec.reason = "hole has " + std::to_string(loop.size()) + " edges, more than the limit of " +
                   std::to_string(options_.max_edges);
    } else if (loop.size() == 3 && IsFacet(start.facet(), loop)) {
      rec.reason = "filling would duplicate the facet beside it: the shell is a sheet, not a hole";
    }
    if (!rec.reason.empty()) {
      report_.left_open.push_back(std::move(rec));
      return;
    }
    rec.facets_added = Fill(loop, rec.centroid);
    report_.facets_added += rec.facets_added;
    report_.filled.push_back(std::move(rec));
  }

  bool IsFacet(uint32_t f, const std::vector<uint32_t>& loop) const {
    const Facet& fc = mesh_.facets[f];
    return std::is_permutation(fc.begin(), fc.end(), loop.begin());
  }

  uint32_t Fill(const std::vector<uint32_t>& loop, Vec3 centroid) {
    const size_t before = mesh_.facets.size();
    Vec3 normal = NewellNormal(mesh_, loop);
    if (loop.size() <= kMaxEarClippingVertices && Norm(normal) > 0.0 &&
        EarClip(mesh_, loop, normal, mesh_.facets)) {
      return static_cast<uint32_t>(mesh_.facets.size() - before);
    }
    const uint32_t c = static_cast<uint32_t>(mesh_.vertices.size());
    mesh_.vertices.push_back(centroid);
    ++report_.vertices_added;
    for (size_t i = 0; i < loop.size(); ++i) {
      mesh_.facets.push_back({loop[i], loop[(i + 1) % loop.size()], c});
    }
    return static_cast<uint32_t>(mesh_.facets.size() - before);
  }

  Mesh& mesh_;
  const MeshTopology& topo_;
  const ShellSet& shells_;
  const HoleFillOptions& options_;
  std::unordered_map<uint32_t, SideRef> ending_at_;  // vertex -> the open side ending there
  std::unordered_set<uint32_t> pinched_;             // vertices where two open sides end
  std::unordered_set<uint32_t> visited_;
  HoleFillReport report_;
};

}  // namespace

HoleFillReport FillHoles(Mesh& mesh, const MeshTopology& topology, const ShellSet& shells,
                         const HoleFillOptions& options) {
  return HoleFiller(mesh, topology, shells, options).Run();
}

}  // namespace fdm::mesh
