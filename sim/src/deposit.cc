#include "fdm/sim/deposit.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace fdm::sim {
namespace {

// Intervals this close are one: z steps are whole micrometres, so layers of heights that are not
// (0.0025 in ticks) meet within a micrometre or two.
constexpr float kTouchMm = 0.0025f;

struct Range {
  double lo = 1.0, hi = 0.0;  // empty when lo > hi
  bool empty() const { return lo > hi; }
  void Join(const Range& r) {
    if (r.empty()) return;
    if (empty()) {
      *this = r;
    } else {
      lo = std::min(lo, r.lo);
      hi = std::max(hi, r.hi);
    }
  }
};

// x where the disc at (cx, cy) of radius r meets the line at height y.
Range DiscChord(double cx, double cy, double r, double y) {
  const double d2 = r * r - (y - cy) * (y - cy);
  if (d2 < 0.0) return {};
  const double s = std::sqrt(d2);
  return {cx - s, cx + s};
}

// x where `lo <= c x + d <= hi`.
Range Linear(double c, double d, double lo, double hi) {
  if (std::abs(c) < 1e-15) return (d >= lo && d <= hi) ? Range{-1e300, 1e300} : Range{};
  double a = (lo - d) / c, b = (hi - d) / c;
  if (a > b) std::swap(a, b);
  return {a, b};
}

}  // namespace

struct Deposit::Tile {
  struct Cell {
    ZInterval first;
    uint32_t more = 0;  // 1 + index into `overflow` when the cell holds several intervals
  };
  std::array<Cell, kTileSize * kTileSize> cells{};
  std::vector<std::vector<ZInterval>> overflow;

  void Add(Cell& c, float lo, float hi) {
    if (c.more == 0) {
      ZInterval& f = c.first;
      if (f.hi <= f.lo) {
        f = {lo, hi};
        return;
      }
      if (lo <= f.hi + kTouchMm && hi >= f.lo - kTouchMm) {
        f.lo = std::min(f.lo, lo);
        f.hi = std::max(f.hi, hi);
        return;
      }
      std::vector<ZInterval> v;
      if (lo < f.lo) {
        v = {{lo, hi}, f};
      } else {
        v = {f, {lo, hi}};
      }
      overflow.push_back(std::move(v));
      c.more = static_cast<uint32_t>(overflow.size());
      return;
    }
    std::vector<ZInterval>& v = overflow[c.more - 1];
    // The common case: on top of, or touching, the highest interval.
    if (lo >= v.back().lo - kTouchMm) {
      if (lo <= v.back().hi + kTouchMm) {
        v.back().hi = std::max(v.back().hi, hi);
        v.back().lo = std::min(v.back().lo, lo);
      } else {
        v.push_back({lo, hi});
      }
      return;
    }
    auto it = std::lower_bound(v.begin(), v.end(), lo,
                               [](const ZInterval& a, float z) { return a.lo < z; });
    it = v.insert(it, {lo, hi});
    // Merge with the one before, then swallow the ones after that it reaches.
    if (it != v.begin() && std::prev(it)->hi + kTouchMm >= it->lo) {
      std::prev(it)->hi = std::max(std::prev(it)->hi, it->hi);
      it = std::prev(v.erase(it));
    }
    auto next = std::next(it);
    while (next != v.end() && next->lo <= it->hi + kTouchMm) {
      it->hi = std::max(it->hi, next->hi);
      next = v.erase(next);
      it = std::prev(next);
    }
  }
};

Deposit::Deposit(double cell_mm) : cell_mm_(cell_mm) {}
Deposit::~Deposit() = default;
Deposit::Deposit(Deposit&&) noexcept = default;
Deposit& Deposit::operator=(Deposit&&) noexcept = default;

static uint64_t KeyOf(int64_t ti, int64_t tj) {
  return (uint64_t{static_cast<uint32_t>(ti)} << 32) | static_cast<uint32_t>(tj);
}

Deposit::Tile& Deposit::TileAt(int64_t ti, int64_t tj) {
  const uint64_t key = KeyOf(ti, tj);
  if (last_tile_ != nullptr && key == last_key_) return *last_tile_;
  std::unique_ptr<Tile>& t = tiles_[key];
  if (!t) t = std::make_unique<Tile>();
  last_key_ = key;
  last_tile_ = t.get();
  return *t;
}

const Deposit::Tile* Deposit::FindTile(int64_t ti, int64_t tj) const {
  auto it = tiles_.find(KeyOf(ti, tj));
  return it == tiles_.end() ? nullptr : it->second.get();
}

void Deposit::AddRun(int64_t j, int64_t i0, int64_t i1, float lo, float hi) {
  const int64_t tj = j >> kTileBits;
  const int64_t cj = j & (kTileSize - 1);
  for (int64_t i = i0; i <= i1;) {
    const int64_t ti = i >> kTileBits;
    Tile& t = TileAt(ti, tj);
    const int64_t end = std::min(i1, (ti << kTileBits) + kTileSize - 1);
    for (; i <= end; ++i) t.Add(t.cells[cj * kTileSize + (i & (kTileSize - 1))], lo, hi);
  }
}

void Deposit::AddSegment(double x0, double y0, double x1, double y1, double width_mm,
                         double z_top_mm, double thickness_mm) {
  const double r = width_mm / 2.0;
  if (!(r > 0.0) || !(thickness_mm > 0.0)) return;
  const float lo = static_cast<float>(z_top_mm - thickness_mm), hi = static_cast<float>(z_top_mm);
  const double c = cell_mm_;
  const double len = std::hypot(x1 - x0, y1 - y0);
  const double ux = len > 0 ? (x1 - x0) / len : 1.0, uy = len > 0 ? (y1 - y0) / len : 0.0;
  const int64_t j0 = static_cast<int64_t>(std::ceil((std::min(y0, y1) - r) / c - 0.5));
  const int64_t j1 = static_cast<int64_t>(std::floor((std::max(y0, y1) + r) / c - 0.5));
  for (int64_t j = j0; j <= j1; ++j) {
    const double y = (static_cast<double>(j) + 0.5) * c;
    Range x = DiscChord(x0, y0, r, y);
    x.Join(DiscChord(x1, y1, r, y));
    if (len > 0) {
      // The band: |(p - a) . n| <= r and 0 <= (p - a) . u <= len, with n = (-uy, ux).
      Range band = Linear(-uy, (y - y0) * ux + x0 * uy, -r, r);
      const Range along = Linear(ux, (y - y0) * uy - x0 * ux, 0.0, len);
      band.lo = std::max(band.lo, along.lo);
      band.hi = std::min(band.hi, along.hi);
      x.Join(band);
    }
    if (x.empty()) continue;
    const int64_t i0 = static_cast<int64_t>(std::ceil(x.lo / c - 0.5));
    const int64_t i1 = static_cast<int64_t>(std::floor(x.hi / c - 0.5));
    if (i0 <= i1) AddRun(j, i0, i1, lo, hi);
  }
}

std::span<const ZInterval> Deposit::Column(int64_t i, int64_t j) const {
  const Tile* t = FindTile(i >> kTileBits, j >> kTileBits);
  if (t == nullptr) return {};
  const Tile::Cell& cell = t->cells[(j & (kTileSize - 1)) * kTileSize + (i & (kTileSize - 1))];
  if (cell.more != 0) return t->overflow[cell.more - 1];
  if (cell.first.hi <= cell.first.lo) return {};
  return {&cell.first, 1};
}

void Deposit::ForEachColumn(
    const std::function<void(int64_t, int64_t, std::span<const ZInterval>)>& fn) const {
  for (const auto& [key, tile] : tiles_) {
    const int64_t ti = static_cast<int32_t>(key >> 32),
                  tj = static_cast<int32_t>(key & 0xffffffffu);
    for (int64_t cj = 0; cj < kTileSize; ++cj) {
      for (int64_t ci = 0; ci < kTileSize; ++ci) {
        const Tile::Cell& cell = tile->cells[cj * kTileSize + ci];
        std::span<const ZInterval> col;
        if (cell.more != 0) {
          col = tile->overflow[cell.more - 1];
        } else if (cell.first.hi > cell.first.lo) {
          col = {&cell.first, 1};
        } else {
          continue;
        }
        fn((ti << kTileBits) + ci, (tj << kTileBits) + cj, col);
      }
    }
  }
}

double Deposit::VolumeMm3() const {
  double h = 0.0;
  ForEachColumn([&](int64_t, int64_t, std::span<const ZInterval> col) {
    for (const ZInterval& z : col) h += static_cast<double>(z.hi) - z.lo;
  });
  return h * cell_mm_ * cell_mm_;
}

CellBounds Deposit::Bounds() const {
  CellBounds b;
  bool any = false;
  ForEachColumn([&](int64_t i, int64_t j, std::span<const ZInterval>) {
    if (!any) {
      b = {i, j, i, j};
      any = true;
    }
    b.x0 = std::min(b.x0, i);
    b.y0 = std::min(b.y0, j);
    b.x1 = std::max(b.x1, i);
    b.y1 = std::max(b.y1, j);
  });
  return b;
}

uint64_t Deposit::MemoryBytes() const {
  uint64_t bytes = 0;
  for (const auto& [key, tile] : tiles_) {
    bytes += sizeof(Tile);
    for (const auto& v : tile->overflow) bytes += v.capacity() * sizeof(ZInterval);
  }
  return bytes;
}

}  // namespace fdm::sim
