// LinkNoise: the noise of one direction of a serial line: bits flipped at a rate per bit and
// whole bytes dropped at a rate per byte, each drawn from its own seeded stream, so a run with
// the same seed and the same bytes damages the same bits. Rates may change at any time.
//
// Thread-safety: none (the serve loop's I/O thread owns it).
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

namespace fdm::sim {

class LinkNoise {
 public:
  explicit LinkNoise(uint64_t seed);

  // REQUIRES: 0 <= bit_error_rate < 1, 0 <= drop_rate < 1.
  void SetRates(double bit_error_rate, double drop_rate);
  bool active() const { return bit_error_rate_ > 0.0 || drop_rate_ > 0.0; }

  // Appends `in` to `out` as it arrives on the far side.
  void Apply(std::span<const uint8_t> in, std::vector<uint8_t>& out);

  uint64_t bits_flipped() const { return flips_; }
  uint64_t bytes_dropped() const { return drops_; }

 private:
  void DrawFlip();

  std::mt19937_64 flip_rng_, drop_rng_;
  double bit_error_rate_ = 0.0, drop_rate_ = 0.0;
  uint64_t next_flip_ = UINT64_MAX;  // bits to pass before the next flip
  uint64_t flips_ = 0, drops_ = 0;
};

}  // namespace fdm::sim
