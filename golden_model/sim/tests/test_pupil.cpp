#include <gtest/gtest.h>

#include "carmen/sim/pupil.h"

namespace carmen::sim {
namespace {

TEST(Pupil, CanaryMapHas36ValidSubapertures) {
  const PupilGrid pupil(TelescopeConfig{});
  ASSERT_EQ(pupil.nvalid(), 36);
  // Rows 3, 5, 7, 6 (centre obscured), 7, 5, 3 from the bottom.
  std::vector<int> per_row(7, 0);
  for (const auto& s : pupil.valid_subaps()) ++per_row[s.row];
  EXPECT_EQ(per_row, (std::vector<int>{3, 5, 7, 6, 7, 5, 3}));
  // Row-major from the lower-left: rows non-decreasing, columns increasing within a row.
  for (std::size_t i = 1; i < pupil.valid_subaps().size(); ++i) {
    const auto& a = pupil.valid_subaps()[i - 1];
    const auto& b = pupil.valid_subaps()[i];
    EXPECT_TRUE(a.row < b.row || (a.row == b.row && a.col < b.col));
  }
}

TEST(Pupil, SamplesAreCentredAndMaskAreaMatchesAnnulus) {
  TelescopeConfig cfg;
  cfg.pixels_per_subap = 32;  // fine sampling: the area error of a pixelated annulus ~ 1/n
  const PupilGrid pupil(cfg);
  EXPECT_DOUBLE_EQ(pupil.coord_m(0), -pupil.coord_m(pupil.n() - 1));
  const double area = pupil.npix_pupil() * pupil.dx_m() * pupil.dx_m();
  const double expected =
      kPi / 4.0 * cfg.diameter_m * cfg.diameter_m * (1.0 - cfg.obscuration * cfg.obscuration);
  EXPECT_NEAR(area / expected, 1.0, 5e-3);
}

TEST(Pupil, BadConfigIsRejected) {
  TelescopeConfig cfg;
  cfg.obscuration = 1.2;
  EXPECT_THROW(PupilGrid{cfg}, std::invalid_argument);
  cfg = TelescopeConfig{};
  cfg.diameter_m = -1.0;
  EXPECT_THROW(PupilGrid{cfg}, std::invalid_argument);
}

}  // namespace
}  // namespace carmen::sim
