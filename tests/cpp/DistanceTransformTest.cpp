// Exact EDT against brute force.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "hybridmap/DistanceTransform.hpp"

using hybridmap::DoubleArray;
using hybridmap::StateArray;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

DoubleArray brute_force(const StateArray& obs, double sx, double sy, bool border) {
  const int rows = static_cast<int>(obs.rows()), cols = static_cast<int>(obs.cols());
  DoubleArray out(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      double best = kInf;
      for (int r2 = -1; r2 <= rows; ++r2)
        for (int c2 = -1; c2 <= cols; ++c2) {
          const bool outside = r2 < 0 || r2 >= rows || c2 < 0 || c2 >= cols;
          const bool is_obstacle = outside ? border : obs(r2, c2) != 0;
          if (!is_obstacle) continue;
          best = std::min(best, std::hypot(sx * (c - c2), sy * (r - r2)));
        }
      out(r, c) = best;
    }
  return out;
}

StateArray random_obstacles(std::mt19937& rng, int rows, int cols, double density) {
  std::bernoulli_distribution b(density);
  StateArray a(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) a(r, c) = b(rng) ? static_cast<std::uint8_t>(1 + rng() % 200) : 0;
  return a;
}

void expect_equal(const DoubleArray& got, const DoubleArray& want) {
  ASSERT_EQ(got.rows(), want.rows());
  ASSERT_EQ(got.cols(), want.cols());
  for (Eigen::Index i = 0; i < got.size(); ++i) {
    if (std::isinf(want.data()[i])) {
      EXPECT_TRUE(std::isinf(got.data()[i])) << "at " << i;
    } else {
      EXPECT_NEAR(got.data()[i], want.data()[i], 1e-9 * (1.0 + want.data()[i])) << "at " << i;
    }
  }
}

}  // namespace

TEST(DistanceTransform, MatchesBruteForceOnRandomArraysWithAndWithoutBorder) {
  std::mt19937 rng(12345);
  const double spacings[][2] = {{1.0, 1.0}, {0.07, 0.07}, {1.0, 3.0}, {2.5, 0.4}};
  for (int trial = 0; trial < 120; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 13);
    const int cols = 1 + static_cast<int>(rng() % 13);
    const double density = std::array<double, 4>{0.0, 0.03, 0.15, 0.6}[trial % 4];
    const StateArray obs = random_obstacles(rng, rows, cols, density);
    const auto& sp = spacings[trial % 4 == 0 ? (trial / 4) % 4 : trial % 4];
    for (bool border : {false, true}) {
      SCOPED_TRACE(testing::Message() << "trial " << trial << " " << rows << "x" << cols << " border " << border
                                      << " spacing " << sp[0] << "," << sp[1]);
      expect_equal(hybridmap::distance_transform(obs, sp[0], sp[1], border), brute_force(obs, sp[0], sp[1], border));
    }
  }
}

TEST(DistanceTransform, NoObstacleAndNoBorderIsInfiniteEverywhere) {
  StateArray obs = StateArray::Zero(4, 7);
  const DoubleArray d = hybridmap::distance_transform(obs, 1.0, 1.0, false);
  EXPECT_TRUE(d.isInf().all());
}

TEST(DistanceTransform, BorderAloneGivesDistanceToTheRingOutsideTheArray) {
  StateArray obs = StateArray::Zero(5, 9);
  const DoubleArray d = hybridmap::distance_transform(obs, 0.5, 2.0, true);
  // Cell (row 2, col 4) is 3 rows (6.0) and 5 columns (2.5) from the ring: nearest is x.
  EXPECT_DOUBLE_EQ(d(2, 4), 2.5);
  EXPECT_DOUBLE_EQ(d(0, 0), 0.5);
}

TEST(DistanceTransform, ObstacleCellsAreZeroAndASingleObstacleGivesEuclideanDistance) {
  StateArray obs = StateArray::Zero(6, 8);
  obs(1, 2) = 1;
  const DoubleArray d = hybridmap::distance_transform(obs, 0.07, 0.07, false);
  EXPECT_EQ(d(1, 2), 0.0);
  EXPECT_NEAR(d(5, 7), 0.07 * std::hypot(5.0, 4.0), 1e-12);
}

TEST(DistanceTransform, WorksOnAStridedBlockOfALargerArray) {
  std::mt19937 rng(7);
  const StateArray big = random_obstacles(rng, 20, 20, 0.1);
  const StateArray block = big.block(3, 4, 9, 11);
  const DoubleArray via_ref = hybridmap::distance_transform(big.block(3, 4, 9, 11), 1.0, 2.0, true);
  expect_equal(via_ref, brute_force(block, 1.0, 2.0, true));
}

TEST(DistanceTransform, EmptyArrayGivesEmptyResult) {
  StateArray obs(0, 5);
  EXPECT_EQ(hybridmap::distance_transform(obs, 1.0, 1.0, true).size(), 0);
}

TEST(DistanceTransform, RejectsNonPositiveOrNonFiniteSpacing) {
  StateArray obs = StateArray::Zero(3, 3);
  EXPECT_THROW(hybridmap::distance_transform(obs, 0.0, 1.0, false), hybridmap::InvalidArgument);
  EXPECT_THROW(hybridmap::distance_transform(obs, 1.0, -2.0, false), hybridmap::InvalidArgument);
  EXPECT_THROW(hybridmap::distance_transform(obs, std::nan(""), 1.0, false), hybridmap::InvalidArgument);
  EXPECT_THROW(hybridmap::distance_transform(obs, 1.0, kInf, false), hybridmap::InvalidArgument);
  try {
    hybridmap::distance_transform(obs, 0.0, 1.0, false);
  } catch (const hybridmap::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("spacing_x = 0"), std::string::npos);
  }
}

TEST(DistanceTransform, RowsStreamedEqualTheWholeTransformBitForBit) {
  std::mt19937 rng(11);
  for (const bool border : {true, false}) {
    const StateArray obs = random_obstacles(rng, 23, 31, 0.05);
    const DoubleArray whole = hybridmap::distance_transform(obs, 0.07, 0.03, border);
    DoubleArray streamed(obs.rows(), obs.cols());
    Eigen::Index next = 0;
    hybridmap::distance_transform_rows(obs, 0.07, 0.03, border, [&](Eigen::Index r, const double* row) {
      EXPECT_EQ(r, next++);  // row 0 first, every row once
      for (Eigen::Index c = 0; c < obs.cols(); ++c) streamed(r, c) = row[c];
    });
    EXPECT_EQ(next, obs.rows());
    EXPECT_TRUE((streamed == whole).all());
  }
}

TEST(DistanceTransform, ColumnsGiveChosenRowsAgainAtAnySpacing) {
  std::mt19937 rng(5);
  const StateArray obs = random_obstacles(rng, 17, 12, 0.08);
  const hybridmap::DistanceColumns columns(obs, true);
  for (const auto& [sx, sy] : {std::pair{1.0, 1.0}, std::pair{0.05, 0.09}}) {
    const DoubleArray whole = hybridmap::distance_transform(obs, sx, sy, true);
    std::vector<Eigen::Index> seen;
    columns.emit_rows(sx, sy, {9, 2, 16}, [&](Eigen::Index r, const double* row) {
      seen.push_back(r);
      for (Eigen::Index c = 0; c < obs.cols(); ++c) EXPECT_EQ(row[c], whole(r, c));
    });
    EXPECT_EQ(seen, (std::vector<Eigen::Index>{9, 2, 16}));
  }
  EXPECT_THROW(columns.emit_rows(1.0, 1.0, {17}, [](Eigen::Index, const double*) {}), hybridmap::InvalidArgument);
}
