// LossEstimate: the byte loss rate of a line, estimated from what became of the DATA frames sent
// on it, and the frame size that carries the most payload per byte sent at that rate.
//
// A byte is damaged or dropped at some rate r, so a frame of w bytes arrives whole with
// probability (1 - r)^w, about e^(-r w); a frame of payload P and overhead O then delivers
// e^(-r (P + O)) P / (P + O) payload bytes per byte sent, which peaks at P(P + O) = O / r. The
// rate is the number of frames lost over the bytes they were exposed for (a frame delivered
// counts its size; a lost one, half its size: its first bad byte was on average halfway), both
// decayed by 1/64 per frame, so it follows the line within about 64 frames.
//
// Guarantees: with no loss observed the rate is 0 and the best payload is unbounded (a caller
// clamps it); the rate never goes negative. Thread-safety: none (a value type of a session).
#pragma once

#include <cstddef>

namespace fdm::hwlink {

class LossEstimate {
 public:
  // One transmission of a frame of `wire_bytes` (header, payload and CRC, before escaping).
  void Delivered(size_t wire_bytes);
  void Lost(size_t wire_bytes);
  // Forgets everything observed (a new line).
  void Reset() { *this = LossEstimate{}; }

  // Lost bytes per byte sent, estimated.
  double rate() const;
  // Expected payload bytes delivered per byte sent, for a frame of `payload` bytes.
  double Goodput(size_t payload) const;
  // The payload size at which Goodput peaks, rounded down, at least 1; SIZE_MAX at rate 0.
  size_t BestPayload() const;

 private:
  void Decay();

  double lost_ = 0;      // frames lost, decayed
  double exposure_ = 0;  // bytes those and the delivered frames were exposed for, decayed
};

}  // namespace fdm::hwlink
