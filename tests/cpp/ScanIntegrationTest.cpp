// Tests of the scan checks and beam directions shared by the window and the dense grid.
#include "hybridmap/ScanIntegration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "hybridmap/Angles.hpp"

using namespace hybridmap;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Scan {
  std::vector<double> ranges, angles;
  double max_range = 4.0;
  ScanView view() const { return ScanView{ranges.data(), angles.data(), ranges.size(), max_range}; }
};

// The message of the InvalidArgument `f` throws ("" when it throws nothing).
template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ScanIntegration, BeamValidIsFiniteAndPositive) {
  EXPECT_TRUE(beam_valid(0.01));
  EXPECT_TRUE(beam_valid(4.0));
  EXPECT_TRUE(beam_valid(1e299));
  EXPECT_FALSE(beam_valid(0.0));
  EXPECT_FALSE(beam_valid(-1.0));
  EXPECT_FALSE(beam_valid(kNaN));
  EXPECT_FALSE(beam_valid(kInf));
  EXPECT_FALSE(beam_valid(-kInf));
}

TEST(ScanIntegration, ValidateScanCountsUsableBeams) {
  const Scan s{{1.0, 4.0, 7.0, kNaN, 0.0, -2.0, kInf}, {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6}};
  // Ranges at or beyond max_range are usable ("no return"); NaN, 0, negative and inf are not.
  EXPECT_EQ(validate_scan(Pose2D{}, s.view(), InvalidBeams::Drop), 3u);
  const Scan empty;
  EXPECT_EQ(validate_scan(Pose2D{}, empty.view(), InvalidBeams::Reject), 0u);
}

TEST(ScanIntegration, RejectNamesTheFirstBadBeamAndItsValue) {
  const Scan s{{1.0, 2.0, -2.0, kNaN}, {0.0, 0.1, 0.2, 0.3}};
  const std::string msg = error_of([&] { validate_scan(Pose2D{}, s.view(), InvalidBeams::Reject); });
  EXPECT_NE(msg.find("beam 2 range = -2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("accepted"), std::string::npos) << msg;
}

TEST(ScanIntegration, RejectsBadPosesMaxRangesAnglesAndMissingData) {
  const Scan s{{1.0}, {0.0}};
  for (const Pose2D& p : {Pose2D{kNaN, 0, 0}, Pose2D{0, kInf, 0}, Pose2D{0, 0, kNaN}}) {
    EXPECT_NE(error_of([&] { validate_scan(p, s.view(), InvalidBeams::Drop); }).find("pose"), std::string::npos);
  }
  for (double r : {0.0, -1.0, kNaN, kInf}) {
    Scan bad = s;
    bad.max_range = r;
    EXPECT_NE(error_of([&] { validate_scan(Pose2D{}, bad.view(), InvalidBeams::Drop); }).find("max_range"),
              std::string::npos);
  }
  const Scan bad_angle{{1.0, 1.0}, {0.0, kNaN}};
  // Angles are never dropped: a scan whose geometry is unknown cannot be placed.
  EXPECT_NE(error_of([&] { validate_scan(Pose2D{}, bad_angle.view(), InvalidBeams::Drop); }).find("beam 1 angle"),
            std::string::npos);
  const ScanView no_data{nullptr, nullptr, 3, 4.0};
  EXPECT_FALSE(error_of([&] { validate_scan(Pose2D{}, no_data, InvalidBeams::Drop); }).empty());
}

TEST(ScanIntegration, ExtentAcceptsExactlyTheRepresentableLattice) {
  const double cell = 0.07, range = 4.0;
  const double limit = kMaxCellCoordinate * cell;
  EXPECT_NO_THROW(validate_extent(Pose2D{limit - 2.0 * range, -(limit - 2.0 * range), 0.0}, range, cell));
  EXPECT_THROW(validate_extent(Pose2D{limit, 0.0, 0.0}, range, cell), InvalidArgument);
  EXPECT_THROW(validate_extent(Pose2D{0.0, -limit, 0.0}, range, cell), InvalidArgument);
  EXPECT_THROW(validate_extent(Pose2D{0.0, 0.0, 0.0}, 2.0 * limit, cell), InvalidArgument);
}

TEST(ScanIntegration, BeamDirectionsAreTheUnitVectorsAtHeadingPlusAngle) {
  BeamDirections dirs;
  std::vector<double> cx, cy;
  Scan s{{1, 1, 1, 1, 1}, {-kPi / 2, -0.3, 0.0, 1.0, kPi}};
  for (double theta : {0.0, 0.7, -2.5}) {
    dirs.compute(s.view(), theta, cx, cy);
    ASSERT_EQ(cx.size(), s.angles.size());
    for (std::size_t i = 0; i < s.angles.size(); ++i) {
      EXPECT_NEAR(cx[i], std::cos(theta + s.angles[i]), 1e-14);
      EXPECT_NEAR(cy[i], std::sin(theta + s.angles[i]), 1e-14);
    }
  }
}

TEST(ScanIntegration, BeamDirectionsFollowChangedAngles) {
  BeamDirections dirs;
  std::vector<double> cx, cy;
  Scan a{{1, 1}, {0.0, 0.5}};
  dirs.compute(a.view(), 0.0, cx, cy);
  Scan b{{1, 1, 1}, {1.0, 1.5, 2.0}};  // another laser: new count and new angles
  dirs.compute(b.view(), 0.0, cx, cy);
  ASSERT_EQ(cx.size(), 3u);
  EXPECT_NEAR(cx[1], std::cos(1.5), 1e-15);
  Scan c{{1, 1, 1}, {1.0, 1.5, -2.0}};  // same count, one angle changed
  dirs.compute(c.view(), 0.0, cx, cy);
  EXPECT_NEAR(cy[2], std::sin(-2.0), 1e-15);
}
