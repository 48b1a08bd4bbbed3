/// @file OctomapReference.hpp
/// @brief The OctoMap reference of DESIGN §4: an `octomap::OcTree` (Hornung et al., "OctoMap: an
///        efficient probabilistic 3D mapping framework based on octrees", Auton. Robots 2013) at
///        the resolution of our cells, fed the same 2D scans with the same sensor model, and read
///        back on its z = 0 slice so it can be compared cell by cell with the hybrid map.
///
/// Cell alignment: OctoMap's key along an axis is floor(x / res) + 2^15 and a key covers
/// [(k - 2^15) res, (k - 2^15 + 1) res), so the voxel of key (gx + 2^15, gy + 2^15, 2^15) is
/// exactly our global cell (gx, gy) (covering [gx res, (gx+1) res) x [gy res, (gy+1) res)) in the
/// z-layer [0, res). Scans are inserted with the sensor origin and all end points at z = 0, so
/// every ray stays in that layer and the tree never prunes (a voxel's 8 siblings never all exist).
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "hybridmap/ScanIntegration.hpp"
#include "hybridmap/SensorModel.hpp"
#include "hybridmap/types.hpp"

namespace octomap {
class OcTree;
class Pointcloud;
}  // namespace octomap

namespace hybridmap {

/// An OctoMap occupancy octree used as a reference for the 2D maps of this package.
///
/// Scans go through `OcTree::insertPointCloud` (discretize = false): per scan, each voxel is
/// updated at most once and an end point wins over a pass-through — the same semantics as our
/// window. The tree's hit/miss probabilities and clamping thresholds come from the SensorModel;
/// its occupancy threshold is the model's p_occupied (only used by OctoMap itself, e.g. for the
/// `.bt` export; our classification always goes through SensorModel::classify).
class OctomapReference {
 public:
  /// @param[in] resolution voxel edge in metres = our cell size (> 0, finite)
  /// @param[in] model      sensor model whose p_hit, p_miss, p_min, p_max, p_occupied configure
  ///                       the tree and whose thresholds classify cells
  /// @throws InvalidArgument naming the bad value.
  explicit OctomapReference(double resolution = 0.07, const SensorModel& model = SensorModel());
  ~OctomapReference();
  OctomapReference(OctomapReference&&) noexcept;
  OctomapReference& operator=(OctomapReference&&) noexcept;
  OctomapReference(const OctomapReference&) = delete;
  OctomapReference& operator=(const OctomapReference&) = delete;

  double resolution() const { return resolution_; }
  const SensorModel& model() const { return model_; }

  /// Integrates one planar laser scan (DESIGN §4: points and sensor origin at z = 0).
  ///
  /// Beam i leaves the sensor at heading pose.theta + angles[i]. A beam with
  /// max_range <= ranges[i] < inf is a no-return: it marks free space up to max_range and no
  /// occupied cell (its end point is placed one voxel beyond max_range and OctoMap's maxrange
  /// cut-off turns it into a free-only ray; as for every OctoMap ray, the voxel holding the
  /// ray's end is not marked free). A beam whose range or angle is NaN or infinite, or whose
  /// range is <= 0, is skipped.
  /// @param[in] pose      sensor pose in the world frame (finite)
  /// @param[in] ranges    `count` ranges in metres
  /// @param[in] angles    `count` beam angles in radians, relative to pose.theta
  /// @param[in] count     number of beams
  /// @param[in] max_range range at and beyond which a beam is a no-return (> 0, finite)
  /// @return the number of beams inserted (valid beams, hits and no-returns).
  /// @throws InvalidArgument for a non-finite pose, a bad max_range, or null arrays with count > 0.
  std::size_t insert_scan(const Pose2D& pose, const double* ranges, const double* angles, std::size_t count,
                          double max_range);
  /// @copydoc insert_scan
  /// @throws InvalidArgument also when ranges and angles differ in length.
  std::size_t insert_scan(const Pose2D& pose, const std::vector<double>& ranges, const std::vector<double>& angles,
                          double max_range);
  /// @copydoc insert_scan
  /// The scan as the window takes it (ScanIntegration.hpp); invalid beams are always dropped.
  std::size_t insert_scan(const Pose2D& pose, const ScanView& scan) {
    return insert_scan(pose, scan.ranges, scan.angles, scan.size, scan.max_range);
  }

  /// Log-odds of the voxel at the centre ((gx+0.5) res, (gy+0.5) res, 0.5 res) of a cell:
  /// exactly 0 when OctoMap holds no node there (never observed).
  LogOdds log_odds(Cell c) const;
  /// SensorModel::classify of log_odds(c).
  CellState state(Cell c) const { return model_.classify(log_odds(c)); }

  /// Dense z = 0 slice: data(r, c) is the log-odds of cell (origin.x + c, origin.y + r), rows
  /// growing with y; unknown cells are exactly 0.
  /// @throws InvalidArgument for a negative width or height.
  LogOddsArray slice(Cell origin, CellIndex width, CellIndex height) const;
  /// The slice as a Patch (same data, with its origin).
  Patch patch(Cell origin, CellIndex width, CellIndex height) const {
    return Patch{origin, slice(origin, width, height)};
  }
  /// SensorModel::classify of every cell of slice(origin, width, height).
  StateArray states(Cell origin, CellIndex width, CellIndex height) const;

  /// Inclusive cell bounds of all leaf voxels; false when the tree is empty.
  bool bounds(Cell& min_cell, Cell& max_cell) const;
  /// OctoMap's own estimate of the tree's memory (`OcTree::memoryUsage()`), in bytes.
  std::size_t memory_bytes() const;
  /// Number of leaf voxels (`OcTree::getNumLeafNodes()`).
  std::size_t leaf_count() const;
  /// Number of nodes, inner ones included (`OcTree::size()`).
  std::size_t node_count() const;

  /// Writes the maximum-likelihood tree as an OctoMap binary `.bt` file (for octovis); the tree
  /// itself is left unchanged (`writeBinaryConst`).
  /// @throws InvalidArgument for an empty path; std::runtime_error naming the path if writing fails.
  void write_bt(const std::string& path) const;
  /// Writes the full tree with its log-odds as an OctoMap `.ot` file.
  /// @throws InvalidArgument for an empty path; std::runtime_error naming the path if writing fails.
  void write_ot(const std::string& path) const;

  /// Forgets everything inserted so far.
  void clear();

  /// The wrapped tree (read-only), for callers that want OctoMap's own API.
  const octomap::OcTree& tree() const { return *tree_; }

 private:
  double resolution_;
  SensorModel model_;
  std::unique_ptr<octomap::OcTree> tree_;
  std::unique_ptr<octomap::Pointcloud> cloud_;  // reused across scans to avoid reallocations
};

}  // namespace hybridmap
