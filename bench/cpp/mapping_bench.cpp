// Mapping per scan, side by side in one run (DESIGN §6): the same scans (181 beams, 4 m, 7 cm,
// from poses in a 25 x 20 m office-like world) into (a) the super grid through the robot-centred
// window, (b) one dense global grid, (c) an OctoMap OcTree with insertPointCloud.
// Prints microseconds per scan and the ratios; `--json FILE` also writes them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "hybridmap/DenseGrid.hpp"
#include "hybridmap/LaserSimulator.hpp"
#include "hybridmap/OctomapReference.hpp"
#include "hybridmap/SuperGrid.hpp"
#include "hybridmap/Window.hpp"
#include "hybridmap/WorldRaster.hpp"

using namespace hybridmap;

namespace {

// 25 x 20 m at 5 cm: outer walls, a hallway grid of rooms with 1 m doors.
WorldRaster office() {
  const int W = 500, H = 400;
  StateArray occ = StateArray::Zero(H, W);
  auto wall_x = [&](int y, int x0, int x1) { occ.block(y, x0, 3, x1 - x0) = 1; };
  auto wall_y = [&](int x, int y0, int y1) { occ.block(y0, x, y1 - y0, 3) = 1; };
  wall_x(0, 0, W);
  wall_x(H - 3, 0, W);
  wall_y(0, 0, H);
  wall_y(W - 3, 0, H);
  for (int i = 1; i < 5; ++i) {
    const int x = i * 100;
    wall_y(x, 0, 170);
    wall_y(x, 230, H);
    occ.block(70, x, 20, 3) = 0;  // doors
    occ.block(300, x, 20, 3) = 0;
  }
  wall_x(170, 0, W);
  wall_x(230, 0, W);
  for (int i = 0; i < 5; ++i) {
    occ.block(170, i * 100 + 40, 3, 20) = 0;
    occ.block(230, i * 100 + 40, 3, 20) = 0;
  }
  return WorldRaster(occ, 0.05, 0.05, 0.0, 0.0);
}

struct Scan {
  Pose2D pose;
  std::vector<double> ranges;
};

double time_per_scan(const std::vector<Scan>& scans, const std::function<void(const Scan&)>& insert, int reps) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& s : scans) insert(s);
    const auto t1 = std::chrono::steady_clock::now();
    best =
        std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count() / static_cast<double>(scans.size()));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json;
  int n_scans = 2000, reps = 5;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--json") && i + 1 < argc)
      json = argv[++i];
    else if (!std::strcmp(argv[i], "--scans") && i + 1 < argc)
      n_scans = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = std::atoi(argv[++i]);
  }
  const double cell = 0.07, range = 4.0;
  WorldRaster world = office();
  LaserParams lp;
  lp.max_range = range;
  lp.seed = 1;
  LaserSimulator laser(lp);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.5, 24.5), uy(0.5, 19.5), ut(-M_PI, M_PI);
  std::vector<Scan> scans;
  while (static_cast<int>(scans.size()) < n_scans) {
    Pose2D p{ux(rng), uy(rng), ut(rng)};
    if (!world.disc_free(p.x, p.y, 0.3)) continue;
    scans.push_back(Scan{p, laser.scan(world, p)});
  }
  const std::vector<double>& angles = laser.angles();
  auto view = [&](const Scan& s) { return ScanView{s.ranges.data(), angles.data(), s.ranges.size(), range}; };

  SuperGrid sg(49, cell);
  Window win(Window::min_side(range, cell), cell);
  DenseGrid dense(cell);
  // Warm: every structure has allocated what the world needs before timing.
  for (const auto& s : scans) {
    win.integrate(s.pose, view(s));
    win.transfer(sg);
    dense.integrate(s.pose, view(s));
  }
  OctomapReference octo(cell);
  for (const auto& s : scans) octo.insert_scan(s.pose, view(s));

  const double t_super = time_per_scan(
      scans,
      [&](const Scan& s) {
        win.integrate(s.pose, view(s));
        win.transfer(sg);
      },
      reps);
  const double t_dense = time_per_scan(
      scans, [&](const Scan& s) { dense.integrate(s.pose, view(s)); }, reps);
  const double t_octo = time_per_scan(
      scans, [&](const Scan& s) { octo.insert_scan(s.pose, view(s)); }, std::max(1, reps / 2));

  std::printf("mapping per scan: %d scans, 181 beams, %.1f m range, %.2f m cells, %d x %d grids\n", n_scans, range,
              cell, 49, 49);
  std::printf("  %-32s %10s %10s\n", "structure", "us/scan", "memory MB");
  std::printf("  %-32s %10.2f %10.2f\n", "super grid via window", t_super, sg.memory_bytes() / 1e6);
  std::printf("  %-32s %10.2f %10.2f\n", "dense global grid", t_dense, dense.memory_bytes() / 1e6);
  std::printf("  %-32s %10.2f %10.2f\n", "OctoMap insertPointCloud", t_octo, octo.memory_bytes() / 1e6);
  const double vs_octo = t_octo / t_super, vs_dense = t_super / t_dense;
  std::printf("ratios: OctoMap / super grid = %.1fx faster (target >= 30x): %s\n", vs_octo,
              vs_octo >= 30 ? "PASS" : "MISS");
  std::printf("        super grid / dense grid = %.2fx (target <= 1.3x): %s\n", vs_dense,
              vs_dense <= 1.3 ? "PASS" : "MISS");
  if (!json.empty()) {
    std::ofstream f(json);
    f << "{\"scans\": " << n_scans << ", \"us_per_scan\": {\"supergrid\": " << t_super << ", \"dense\": " << t_dense
      << ", \"octomap\": " << t_octo << "}, \"octomap_over_supergrid\": " << vs_octo
      << ", \"supergrid_over_dense\": " << vs_dense << ", \"memory_bytes\": {\"supergrid\": " << sg.memory_bytes()
      << ", \"dense\": " << dense.memory_bytes() << ", \"octomap\": " << octo.memory_bytes() << "}}\n";
  }
  return 0;
}
