#include <gtest/gtest.h>

#include <cmath>

#include "hybridmap/SensorModel.hpp"

using namespace hybridmap;

TEST(SensorModel, DefaultsAreOctomapsLogOdds) {
  SensorModel m;
  EXPECT_NEAR(m.hit(), 0.8473, 1e-4);
  EXPECT_NEAR(m.miss(), -0.4055, 1e-4);
  EXPECT_NEAR(m.clamp_min(), std::log(0.12 / 0.88), 1e-6);
  EXPECT_NEAR(m.clamp_max(), std::log(0.97 / 0.03), 1e-5);
}

TEST(SensorModel, ApplyClampsToTheBounds) {
  SensorModel m;
  float v = 0.0f;
  for (int i = 0; i < 100; ++i) v = m.apply(v, m.hit());
  EXPECT_FLOAT_EQ(v, m.clamp_max());
  for (int i = 0; i < 100; ++i) v = m.apply(v, m.miss());
  EXPECT_FLOAT_EQ(v, m.clamp_min());
}

TEST(SensorModel, ZeroIsUnknownAndThresholdsSplitStates) {
  SensorModel m;
  EXPECT_EQ(m.classify(0.0f), CellState::Unknown);
  EXPECT_EQ(m.classify(m.miss()), CellState::Free);
  EXPECT_EQ(m.classify(m.hit()), CellState::Occupied);
  EXPECT_EQ(m.classify(0.05f), CellState::Uncertain);
  EXPECT_FALSE(m.is_free(0.0f));
}

TEST(SensorModel, RejectsProbabilitiesOutsideTheirRanges) {
  EXPECT_THROW(SensorModel(0.4), InvalidArgument);
  EXPECT_THROW(SensorModel(0.7, 0.6), InvalidArgument);
  EXPECT_THROW(SensorModel(0.7, 0.4, 0.5), InvalidArgument);
  EXPECT_THROW(SensorModel(0.7, 0.4, 0.12, 0.6), InvalidArgument);
  EXPECT_THROW(SensorModel(std::nan("")), InvalidArgument);
  try {
    SensorModel(1.5);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("p_hit = 1.5"), std::string::npos);
  }
}

TEST(SensorModel, HitDepthLengthensReturnedBeamsUpToTheMaxRange) {
  const SensorModel m(0.7, 0.4, 0.12, 0.97, 0.45, 0.55, 0.02);
  EXPECT_DOUBLE_EQ(m.hit_depth(), 0.02);
  EXPECT_DOUBLE_EQ(m.hit_length(1.0, 4.0), 1.02);
  EXPECT_DOUBLE_EQ(m.hit_length(3.99, 4.0), 4.0);             // never past the max range
  EXPECT_DOUBLE_EQ(SensorModel().hit_length(1.0, 4.0), 1.0);  // default: the end point itself
}

TEST(SensorModel, RejectsANegativeOrNonFiniteHitDepth) {
  EXPECT_THROW(SensorModel(0.7, 0.4, 0.12, 0.97, 0.45, 0.55, -0.01), InvalidArgument);
  EXPECT_THROW(SensorModel(0.7, 0.4, 0.12, 0.97, 0.45, 0.55, std::nan("")), InvalidArgument);
  try {
    SensorModel(0.7, 0.4, 0.12, 0.97, 0.45, 0.55, 2.0);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("hit_depth = 2"), std::string::npos);
  }
}
