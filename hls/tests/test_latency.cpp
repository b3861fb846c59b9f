// The cycle model (carmen_hls/latency.h) against the schedule it describes, counted step by step
// here, and against the MAC-bound limit that issue 6 holds the RTL to.
#include <gtest/gtest.h>

#include "carmen_hls/latency.h"

namespace {

using carmen_hls::PipelineDepths;
using carmen_hls::Shape;

/// The schedule written out: cycle of every step, one per cycle from cycle 1, with layer 2
/// waiting until the h it reads has been written. Returns the cycle of the last layer-2 step.
int last_step_cycle(Shape s, PipelineDepths d) {
  const int g = (s.n_hidden + s.lanes - 1) / s.lanes;
  int cycle = 0;
  for (int k = 0; k < g; ++k)
    for (int i = 0; i < s.n_in; ++i) ++cycle;   // layer-1 step (k, i) issues at `cycle`
  const int h_written = cycle + d.mac + d.act;  // the last group's h is readable from here
  for (int m = 0; m < s.n_out; ++m)
    for (int k = 0; k < g; ++k) {
      ++cycle;
      // Step (m, k) reads h_l[k]; only the last group's h can be late.
      if (k == g - 1 && cycle < h_written) cycle = h_written;
    }
  return cycle;
}

TEST(LatencyModel, MatchesTheScheduleCountedStepByStep) {
  for (int lanes = 1; lanes <= 216; ++lanes) {
    const Shape s = carmen_hls::kCarmenShape(lanes);
    const PipelineDepths d = carmen_hls::kRtlDepths;
    EXPECT_EQ(carmen_hls::interval_cycles(s, d), last_step_cycle(s, d)) << lanes << " lanes";
    EXPECT_EQ(carmen_hls::latency_cycles(s, d),
              last_step_cycle(s, d) + d.mac + carmen_hls::reduce_depth(s) + d.out)
        << lanes << " lanes";
  }
}

TEST(LatencyModel, EqualsTheMacBoundForLaneCountsDividing216AndIsWithin2PercentOfTheListed) {
  for (int lanes : {1, 2, 3, 4, 6, 8, 9, 12, 18, 24, 27, 36, 54, 72, 108, 216}) {
    const Shape s = carmen_hls::kCarmenShape(lanes);
    EXPECT_EQ(carmen_hls::interval_cycles(s, carmen_hls::kRtlDepths) -
                  carmen_hls::bubble_cycles(s, carmen_hls::kRtlDepths),
              carmen_hls::mac_bound_cycles(s))
        << lanes << " lanes";
  }
  for (int lanes : {5, 7, 10, 11, 20, 22, 31, 44, 55, 73, 109, 110}) {
    const Shape s = carmen_hls::kCarmenShape(lanes);
    const double steps = carmen_hls::interval_cycles(s, carmen_hls::kRtlDepths) -
                         carmen_hls::bubble_cycles(s, carmen_hls::kRtlDepths);
    EXPECT_LE(steps, 1.02 * carmen_hls::mac_bound_cycles(s)) << lanes << " lanes";
  }
  // 16 lanes: a mostly empty last group, 3.7% over (datapath.md says so).
  const Shape s16 = carmen_hls::kCarmenShape(16);
  EXPECT_GT(carmen_hls::layer1_steps(s16) + carmen_hls::layer2_steps(s16),
            1.03 * carmen_hls::mac_bound_cycles(s16));
}

TEST(LatencyModel, TheBubbleOnlyAppearsWhenAGroupIsShorterThanThePipeline) {
  const PipelineDepths d = carmen_hls::kRtlDepths;
  EXPECT_EQ(carmen_hls::bubble_cycles(carmen_hls::kCarmenShape(8), d), 0);    // G = 27
  EXPECT_EQ(carmen_hls::bubble_cycles(carmen_hls::kCarmenShape(54), d), 2);   // G = 4
  EXPECT_EQ(carmen_hls::bubble_cycles(carmen_hls::kCarmenShape(216), d), 5);  // G = 1
}

}  // namespace
