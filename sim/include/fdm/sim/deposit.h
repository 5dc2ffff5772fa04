// Deposit: what the machine laid, as a column model. The build plane is cut into square cells
// (MachineModel::deposit_cell_mm, 0.05 mm by default); each cell holds the z intervals that are
// filled above it, sorted and merged where they touch (within 2.5 um: z steps are whole
// micrometres). Cells live in tiles of 64 x 64 allocated when a road first reaches them, so memory
// follows the area built on, not the envelope (a 254 mm envelope at 0.05 mm is 26 million cells).
//
// A road segment is swept as a disc of its laid width (rounded ends and corners) over the layer
// [z_top - thickness, z_top]: every cell whose centre lies within width/2 of the segment gets
// that interval. Coverage is decided at cell centres, so edges are exact to half a cell.
//
// Thread-safety: none; a value that is filled from one thread and then read.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <unordered_map>
#include <vector>

namespace fdm::sim {

struct ZInterval {
  float lo = 0.0f, hi = 0.0f;  // mm
};

// The bounds of what was deposited, in cell indices (cell i spans [i c, (i + 1) c)).
struct CellBounds {
  int64_t x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive; empty when x1 < x0
  bool empty() const { return x1 < x0; }
};

class Deposit {
 public:
  // REQUIRES: cell_mm > 0.
  explicit Deposit(double cell_mm);
  ~Deposit();
  Deposit(Deposit&&) noexcept;
  Deposit& operator=(Deposit&&) noexcept;

  double cell_mm() const { return cell_mm_; }

  // Sweeps a disc of diameter `width_mm` from (x0, y0) to (x1, y1) over [z_top - thickness,
  // z_top]. A zero-length segment lays one disc.
  void AddSegment(double x0, double y0, double x1, double y1, double width_mm, double z_top_mm,
                  double thickness_mm);

  // The intervals above cell (i, j), bottom first; empty where nothing was laid.
  std::span<const ZInterval> Column(int64_t i, int64_t j) const;
  // Calls `fn(i, j, intervals)` for every cell that holds material, tile by tile.
  void ForEachColumn(
      const std::function<void(int64_t i, int64_t j, std::span<const ZInterval>)>& fn) const;

  double VolumeMm3() const;  // the filled intervals times the cell area
  CellBounds Bounds() const;
  uint64_t tiles() const { return tiles_.size(); }
  uint64_t MemoryBytes() const;  // tiles and their interval storage

  static constexpr int kTileBits = 6;  // 64 x 64 cells a tile
  static constexpr int kTileSize = 1 << kTileBits;

 private:
  struct Tile;
  Tile& TileAt(int64_t ti, int64_t tj);
  const Tile* FindTile(int64_t ti, int64_t tj) const;
  void AddRun(int64_t j, int64_t i0, int64_t i1, float lo, float hi);

  double cell_mm_;
  std::unordered_map<uint64_t, std::unique_ptr<Tile>> tiles_;
  Tile* last_tile_ = nullptr;  // the tile AddRun used last, and its key
  uint64_t last_key_ = 0;
};

}  // namespace fdm::sim
