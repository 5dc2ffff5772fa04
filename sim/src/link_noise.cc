#include "fdm/sim/link_noise.h"

namespace fdm::sim {

LinkNoise::LinkNoise(uint64_t seed) : flip_rng_(seed * 2 + 1), drop_rng_(seed * 2 + 2) {}

void LinkNoise::SetRates(double bit_error_rate, double drop_rate) {
  bit_error_rate_ = bit_error_rate;
  drop_rate_ = drop_rate;
  DrawFlip();
}

void LinkNoise::DrawFlip() {
  if (bit_error_rate_ <= 0.0) {
    next_flip_ = UINT64_MAX;
    return;
  }
  next_flip_ = std::geometric_distribution<uint64_t>(bit_error_rate_)(flip_rng_);
}

void LinkNoise::Apply(std::span<const uint8_t> in, std::vector<uint8_t>& out) {
  if (!active()) {
    out.insert(out.end(), in.begin(), in.end());
    return;
  }
  std::bernoulli_distribution drop(drop_rate_);
  for (uint8_t b : in) {
    while (next_flip_ < 8) {
      b ^= static_cast<uint8_t>(1u << next_flip_);
      ++flips_;
      const uint64_t at = next_flip_;
      DrawFlip();
      next_flip_ += at + 1;
    }
    if (next_flip_ != UINT64_MAX) next_flip_ -= 8;
    if (drop_rate_ > 0.0 && drop(drop_rng_)) {
      ++drops_;
      continue;
    }
    out.push_back(b);
  }
}

}  // namespace fdm::sim
