// The loss-rate estimate and the frame size it picks.
#include "fdm/hwlink/loss_estimate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

namespace fdm::hwlink {
namespace {

TEST(LossEstimate, NoLossMeansNoRateAndNoBound) {
  LossEstimate e;
  EXPECT_EQ(e.rate(), 0.0);
  EXPECT_EQ(e.BestPayload(), SIZE_MAX);
  for (int i = 0; i < 100; ++i) e.Delivered(249);
  EXPECT_EQ(e.rate(), 0.0);
  EXPECT_EQ(e.BestPayload(), SIZE_MAX);
  EXPECT_GT(e.Goodput(240), e.Goodput(24));
}

TEST(LossEstimate, RateOfALineDroppingOneBytePerHundred) {
  // Frames of 33 bytes on a line that loses 1 % of bytes: about 28 % of them are lost.
  LossEstimate e;
  std::mt19937 rng(3);
  std::bernoulli_distribution whole(std::pow(0.99, 33));
  for (int i = 0; i < 2000; ++i) whole(rng) ? e.Delivered(33) : e.Lost(33);
  EXPECT_NEAR(e.rate(), 0.01, 0.004);
  // P(P + 9) = 9 / 0.01: about 26 bytes, where the goodput peaks.
  EXPECT_GE(e.BestPayload(), 18u);
  EXPECT_LE(e.BestPayload(), 36u);
  const size_t best = e.BestPayload();
  EXPECT_GE(e.Goodput(best), e.Goodput(best / 2));
  EXPECT_GE(e.Goodput(best), e.Goodput(best * 2));
}

TEST(LossEstimate, FollowsTheLineBackToClean) {
  LossEstimate e;
  for (int i = 0; i < 50; ++i) e.Lost(20);  // every frame lost: a rate of 1 in 10
  EXPECT_LT(e.BestPayload(), 10u);
  for (int i = 0; i < 1000; ++i) e.Delivered(249);
  EXPECT_GT(e.BestPayload(), 240u);
  e.Lost(249);
  e.Reset();
  EXPECT_EQ(e.rate(), 0.0);
}

}  // namespace
}  // namespace fdm::hwlink
