// Timings of the raycast evaluator, run by hand (disabled; not a pass/fail check):
//   build/tests/test_planner --gtest_also_run_disabled_tests --gtest_filter='RaycastTiming.*'
// On the synthetic room, or on an exploration run's final map with SEMEXP_TIMING_RUN=<run dir>
// (map/explore_final.ot and world.json, e.g. reports/bench/run after make bench).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "pipeline/io/map_io.h"
#include "pipeline/planner/raycast.h"
#include "pipeline/planner/visibility.h"
#include "pipeline/world/world.h"
#include "tests/planner/map_changes.h"
#include "tests/planner/synthetic_room.h"

namespace semexp::planner {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// CPU time of the calling thread (ms): less disturbed than wall time on a busy machine.
double ThreadMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

struct TimingMap {
  std::unique_ptr<map::SemanticOcTree> tree;
  world::Aabb bounds;
};

TimingMap LoadTimingMap() {
  TimingMap m;
  const char* run = std::getenv("SEMEXP_TIMING_RUN");
  if (run == nullptr || *run == '\0') {
    m.tree = std::make_unique<map::SemanticOcTree>(test::MakeRoom());
    m.bounds = test::RoomBounds();
    return m;
  }
  const std::filesystem::path dir(run);
  m.tree = io::ReadSemanticTree(dir / "map" / "explore_final.ot");
  m.bounds = world::LoadWorld(dir / "world.json").bounds;
  return m;
}

// Random views in known free space of the box.
std::vector<View> FreeViews(const map::SemanticOcTree& tree, const world::Aabb& b, int count) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1), yaw(-3.14159, 3.14159);
  std::vector<View> views;
  while (static_cast<int>(views.size()) < count) {
    const Eigen::Vector3d p = b.min + (b.max - b.min).cwiseProduct(Eigen::Vector3d(
                                          u(rng), u(rng), u(rng)));
    const auto* node = tree.search(p.x(), p.y(), p.z());
    if (node != nullptr && !tree.isNodeOccupied(node)) views.push_back({p, yaw(rng)});
  }
  return views;
}

TEST(RaycastTiming, DISABLED_BuildAndQuery) {
  const TimingMap m = LoadTimingMap();
  const std::vector<View> views = FreeViews(*m.tree, m.bounds, 200);
  for (int levels : {1, 4}) {
    RaycastOptions options;
    options.levels = levels;
    double build_ms = 1e30;
    for (int i = 0; i < 10; ++i) {
      const double b0 = ThreadMs();
      const RaycastEvaluator built(*m.tree, m.bounds, ViewModel{}, options);
      build_ms = std::min(build_ms, ThreadMs() - b0);
    }
    const RaycastEvaluator raycast(*m.tree, m.bounds, ViewModel{}, options);
    VisibleSet out;
    size_t voxels = 0;
    double best = 1e30;
    constexpr int kReps = 9;
    for (int rep = 0; rep < kReps; ++rep) {
      const double t0 = ThreadMs();
      for (const View& v : views) {
        raycast.Visible(v, out);
        voxels += out.size();
      }
      best = std::min(best, (ThreadMs() - t0) / static_cast<double>(views.size()));
    }
    std::printf(
        "levels %d: %zu cells, build %.3f ms, query %.4f ms, %zu voxels/view (CPU, best of %d)\n",
        levels, raycast.dense_map().num_cells(), build_ms, best, voxels / (kReps * views.size()),
        kReps);
    for (int threads : {1, 2}) {
      double best_t = 1e30;
      const Visibility visibility(*m.tree, m.bounds, ViewModel{}, Evaluator::kRaycast, options,
                                  threads);
      for (int rep = 0; rep < 5; ++rep) {
        const auto t0 = Clock::now();
        visibility.ForEachVisible(views, [](size_t, const VisibleSet&) {});
        best_t = std::min(best_t, Ms(t0, Clock::now()) / static_cast<double>(views.size()));
      }
      std::printf("  ForEachVisible on %d thread(s): %.4f ms per view (wall, best of 5)\n",
                  threads, best_t);
    }
  }
}

// Keeping the copy in step with integrator-like scans of the room, against building it afresh.
TEST(RaycastTiming, DISABLED_UpdateAgainstBuild) {
  map::SemanticOcTree tree = test::MakeRoom();
  const world::Aabb bounds = test::RoomBounds();
  RaycastMap persistent(tree, bounds);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(0.5, 5.5), z(0.4, 2.1), yaw(-180, 180);
  double update_ms = 0;
  double build_ms = 0;
  size_t changes = 0;
  constexpr int kFrames = 40;
  for (int frame = 0; frame < kFrames; ++frame) {
    const std::vector<map::NodeChange> c =
        test::ScanFrame(tree, Eigen::Vector3d(x(rng), x(rng), z(rng)), yaw(rng), rng);
    changes += c.size();
    const double t0 = ThreadMs();
    persistent.Update(tree, c);
    const double t1 = ThreadMs();
    const RaycastMap fresh(tree, bounds);
    build_ms += ThreadMs() - t1;
    update_ms += t1 - t0;
  }
  std::printf("%zu cells; per frame: %zu changes, update %.3f ms, build afresh %.3f ms (CPU)\n",
              persistent.dense_map().num_cells(), changes / kFrames, update_ms / kFrames,
              build_ms / kFrames);
}

}  // namespace
}  // namespace semexp::planner
