#include "hybridmap/OctomapReference.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hybridmap {

namespace {

[[noreturn]] void invalid(const char* name, double value, const char* accepted) {
  std::ostringstream os;
  os << name << " = " << value << " is invalid; accepted: " << accepted;
  throw InvalidArgument(os.str());
}

// Key of a cell's centre at z = 0.5 res; false outside OctoMap's +-2^15 voxel range.
bool cell_key(const octomap::OcTree& tree, double res, CellIndex gx, CellIndex gy, octomap::OcTreeKey& key) {
  return tree.coordToKeyChecked((static_cast<double>(gx) + 0.5) * res, (static_cast<double>(gy) + 0.5) * res, 0.5 * res,
                                key);
}

}  // namespace

OctomapReference::OctomapReference(double resolution, const SensorModel& model)
    : resolution_(resolution), model_(model) {
  if (!(std::isfinite(resolution) && resolution > 0.0))
    invalid("resolution", resolution, "a finite length in metres > 0");
  tree_ = std::make_unique<octomap::OcTree>(resolution);
  tree_->setProbHit(model_.p_hit());
  tree_->setProbMiss(model_.p_miss());
  tree_->setClampingThresMin(model_.p_min());
  tree_->setClampingThresMax(model_.p_max());
  tree_->setOccupancyThres(model_.p_occupied());
  cloud_ = std::make_unique<octomap::Pointcloud>();
}

OctomapReference::~OctomapReference() = default;
OctomapReference::OctomapReference(OctomapReference&&) noexcept = default;
OctomapReference& OctomapReference::operator=(OctomapReference&&) noexcept = default;

std::size_t OctomapReference::insert_scan(const Pose2D& pose, const double* ranges, const double* angles,
                                          std::size_t count, double max_range) {
  if (!std::isfinite(pose.x)) invalid("pose.x", pose.x, "a finite coordinate in metres");
  if (!std::isfinite(pose.y)) invalid("pose.y", pose.y, "a finite coordinate in metres");
  if (!std::isfinite(pose.theta)) invalid("pose.theta", pose.theta, "a finite angle in radians");
  if (!(std::isfinite(max_range) && max_range > 0.0)) invalid("max_range", max_range, "a finite range in metres > 0");
  if (count > 0 && (ranges == nullptr || angles == nullptr)) {
    throw InvalidArgument("ranges/angles = null with " + std::to_string(count) +
                          " beams is invalid; accepted: arrays of count values");
  }
  // One voxel past max_range: strictly beyond OctoMap's "<= maxrange" test even in float.
  const double no_return_range = max_range + resolution_;
  octomap::Pointcloud& cloud = *cloud_;
  cloud.clear();
  cloud.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    double r = ranges[i];
    const double a = angles[i];
    if (!std::isfinite(r) || !(r > 0.0) || !std::isfinite(a)) continue;
    if (r >= max_range) r = no_return_range;
    const double heading = pose.theta + a;
    cloud.push_back(static_cast<float>(pose.x + r * std::cos(heading)),
                    static_cast<float>(pose.y + r * std::sin(heading)), 0.0f);
  }
  if (cloud.size() == 0) return 0;
  const octomap::point3d origin(static_cast<float>(pose.x), static_cast<float>(pose.y), 0.0f);
  tree_->insertPointCloud(cloud, origin, max_range, /*lazy_eval=*/false, /*discretize=*/false);
  return cloud.size();
}

std::size_t OctomapReference::insert_scan(const Pose2D& pose, const std::vector<double>& ranges,
                                          const std::vector<double>& angles, double max_range) {
  if (ranges.size() != angles.size()) {
    throw InvalidArgument("angles of length " + std::to_string(angles.size()) +
                          " is invalid; accepted: as many angles as ranges (" + std::to_string(ranges.size()) + ")");
  }
  return insert_scan(pose, ranges.data(), angles.data(), ranges.size(), max_range);
}

LogOdds OctomapReference::log_odds(Cell c) const {
  octomap::OcTreeKey key;
  if (!cell_key(*tree_, resolution_, c.x, c.y, key)) return 0.0f;
  const octomap::OcTreeNode* node = tree_->search(key);
  return node == nullptr ? 0.0f : node->getLogOdds();
}

LogOddsArray OctomapReference::slice(Cell origin, CellIndex width, CellIndex height) const {
  if (width < 0) invalid("width", static_cast<double>(width), "an integer >= 0");
  if (height < 0) invalid("height", static_cast<double>(height), "an integer >= 0");
  LogOddsArray out = LogOddsArray::Zero(height, width);
  if (tree_->size() == 0) return out;
  for (CellIndex r = 0; r < height; ++r) {
    float* row = out.data() + r * width;
    for (CellIndex c = 0; c < width; ++c) row[c] = log_odds(Cell{origin.x + c, origin.y + r});
  }
  return out;
}

StateArray OctomapReference::states(Cell origin, CellIndex width, CellIndex height) const {
  const LogOddsArray l = slice(origin, width, height);
  StateArray out(l.rows(), l.cols());
  for (Eigen::Index i = 0; i < l.size(); ++i) out.data()[i] = static_cast<std::uint8_t>(model_.classify(l.data()[i]));
  return out;
}

bool OctomapReference::bounds(Cell& min_cell, Cell& max_cell) const {
  bool any = false;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    // A leaf of edge s centred at x covers [x - s/2, x + s/2): whole multiples of res.
    const double half = 0.5 * it.getSize();
    const auto lo_x = static_cast<CellIndex>(std::llround((it.getX() - half) / resolution_));
    const auto lo_y = static_cast<CellIndex>(std::llround((it.getY() - half) / resolution_));
    const auto hi_x = static_cast<CellIndex>(std::llround((it.getX() + half) / resolution_)) - 1;
    const auto hi_y = static_cast<CellIndex>(std::llround((it.getY() + half) / resolution_)) - 1;
    if (!any) {
      min_cell = Cell{lo_x, lo_y};
      max_cell = Cell{hi_x, hi_y};
      any = true;
    } else {
      min_cell = Cell{std::min(min_cell.x, lo_x), std::min(min_cell.y, lo_y)};
      max_cell = Cell{std::max(max_cell.x, hi_x), std::max(max_cell.y, hi_y)};
    }
  }
  return any;
}

std::size_t OctomapReference::memory_bytes() const { return tree_->memoryUsage(); }
std::size_t OctomapReference::leaf_count() const { return tree_->getNumLeafNodes(); }
std::size_t OctomapReference::node_count() const { return tree_->size(); }

void OctomapReference::write_bt(const std::string& path) const {
  if (path.empty()) throw InvalidArgument("path = '' is invalid; accepted: a writable file path");
  if (!tree_->writeBinaryConst(path)) throw std::runtime_error("cannot write OctoMap binary file '" + path + "'");
}

void OctomapReference::write_ot(const std::string& path) const {
  if (path.empty()) throw InvalidArgument("path = '' is invalid; accepted: a writable file path");
  if (!tree_->write(path)) throw std::runtime_error("cannot write OctoMap file '" + path + "'");
}

void OctomapReference::clear() { tree_->clear(); }

}  // namespace hybridmap
