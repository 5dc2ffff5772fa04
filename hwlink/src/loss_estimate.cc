#include "fdm/hwlink/loss_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "fdm/hwlink/wire.h"

namespace fdm::hwlink {
namespace {

constexpr double kDecay = 63.0 / 64.0;  // per frame observed

}  // namespace

void LossEstimate::Decay() {
  lost_ *= kDecay;
  exposure_ *= kDecay;
}

void LossEstimate::Delivered(size_t wire_bytes) {
  Decay();
  exposure_ += static_cast<double>(wire_bytes);
}

void LossEstimate::Lost(size_t wire_bytes) {
  Decay();
  lost_ += 1;
  exposure_ += static_cast<double>(wire_bytes) / 2;
}

double LossEstimate::rate() const { return exposure_ > 0 ? lost_ / exposure_ : 0.0; }

double LossEstimate::Goodput(size_t payload) const {
  const double p = static_cast<double>(payload), w = p + static_cast<double>(kFrameOverhead);
  return std::exp(-rate() * w) * p / w;
}

size_t LossEstimate::BestPayload() const {
  const double r = rate();
  if (r <= 0) return SIZE_MAX;
  // The positive root of P^2 + O P - O / r = 0.
  const double o = static_cast<double>(kFrameOverhead);
  const double best = (std::sqrt(o * o + 4 * o / r) - o) / 2;
  return best >= static_cast<double>(SIZE_MAX / 2) ? SIZE_MAX
                                                   : std::max<size_t>(1, static_cast<size_t>(best));
}

}  // namespace fdm::hwlink
