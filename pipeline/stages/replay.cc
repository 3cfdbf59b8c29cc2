#include "pipeline/stages/replay.h"

#include <CLI/CLI.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "pipeline/app/cli.h"
#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/core/labels.h"
#include "pipeline/core/progress.h"
#include "pipeline/core/random.h"
#include "pipeline/db/database.h"
#include "pipeline/db/planner_log.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/map_log.h"
#include "pipeline/stages/run_map_states.h"
#include "pipeline/stages/explore_options.h"
#include "pipeline/planner/gains.h"
#include "pipeline/planner/visibility.h"
#include "pipeline/world/world.h"

namespace semexp::stages {

using namespace semexp::planner;  // the algorithms this stage runs

namespace {

const std::vector<std::pair<std::string, ReplayMode>> kModeNames = {
    {"verify", ReplayMode::kVerify}, {"counterfactual", ReplayMode::kCounterfactual}};

}  // namespace

void AddReplayOptions(CLI::App& cli, ReplayOptions& options) {
  app::AddChoice(cli, "--mode", options.mode, kModeNames, "verify | counterfactual");
}

namespace {

struct RecordedIteration {
  int iteration = 0;
  View view;
  int tree_size = 0;
};

std::vector<RecordedIteration> RecordedIterations(db::Database& database) {
  std::vector<RecordedIteration> out;
  for (const db::IterationRow& row : db::ReadIterations(database)) {
    RecordedIteration r;
    r.iteration = row.iteration;
    r.view.position_W = {row.flown.x, row.flown.y, row.flown.z};
    r.view.yaw = row.flown.yaw;
    r.tree_size = row.tree_size;
    out.push_back(r);
  }
  return out;
}

// One row of candidate_scores.
struct Score {
  int iteration;
  int node;
  Utility utility;
  double gain;
  double branch_gain;
  bool chosen;
};

// Appends the scores of `iteration`'s candidates to `scores` (written only when the whole replay
// succeeds, so a failed or killed one leaves the previous scores as they were).
void ScoreCandidates(db::Database& database, int iteration, const Visibility& visibility,
                     const UtilityParams& params, double res, std::vector<Score>& scores) {
  struct Candidate {
    int node;
    int parent;
    View view;
    double path_length = 0;
    std::array<double, kNumUtilities> gain{};
    std::array<double, kNumUtilities> branch{};
  };
  std::vector<Candidate> nodes;
  for (const db::CandidateRow& row : db::ReadCandidates(database, iteration)) {
    Candidate c;
    c.node = row.node;
    c.parent = row.parent.value_or(-1);
    c.view.position_W = {row.view.x, row.view.y, row.view.z};
    c.view.yaw = row.view.yaw;
    nodes.push_back(c);
  }
  // Every candidate's gains at once (spread over the visibility's threads), then the branches.
  std::vector<std::array<double, kNumUtilities>> gains(nodes.size());
  std::vector<size_t> evaluated;  // the root (parent < 0) has no gain
  std::vector<View> wanted;
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].parent < 0) continue;
    evaluated.push_back(i);
    wanted.push_back(nodes[i].view);
  }
  visibility.ForEachVisible(wanted, [&](size_t k, const VisibleSet& visible) {
    gains[evaluated[k]] = AllGains(visible, params, res);
  });
  // Nodes are stored in creation order, so a parent always precedes its children.
  for (size_t i = 0; i < nodes.size(); ++i) {
    Candidate& c = nodes[i];
    if (c.parent < 0) continue;
    const Candidate& p = nodes[static_cast<size_t>(c.parent)];
    c.path_length = p.path_length + (c.view.position_W - p.view.position_W).norm();
    c.gain = gains[i];
    for (int u = 0; u < kNumUtilities; ++u) {
      c.branch[static_cast<size_t>(u)] =
          p.branch[static_cast<size_t>(u)] +
          DiscountedGain(c.gain[static_cast<size_t>(u)], c.path_length, params);
    }
  }
  for (int u = 0; u < kNumUtilities; ++u) {
    int best = 0;
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (nodes[i].branch[static_cast<size_t>(u)] >
          nodes[static_cast<size_t>(best)].branch[static_cast<size_t>(u)]) {
        best = static_cast<int>(i);
      }
    }
    for (size_t i = 0; i < nodes.size(); ++i) {
      scores.push_back({iteration, nodes[i].node, static_cast<Utility>(u),
                        nodes[i].gain[static_cast<size_t>(u)],
                        nodes[i].branch[static_cast<size_t>(u)], static_cast<int>(i) == best});
    }
  }
}

// Replaces candidate_scores by `scores` in one transaction.
void WriteScores(db::Database& database, int64_t run_id, const std::vector<Score>& scores) {
  std::vector<db::CandidateScoreRow> rows;
  rows.reserve(scores.size());
  for (const Score& sc : scores) {
    rows.push_back({sc.iteration, sc.node, std::string(UtilityName(sc.utility)), sc.gain,
                    sc.branch_gain, sc.chosen});
  }
  db::ReplaceCandidateScores(database, run_id, rows);
}

}  // namespace

namespace {

// The loop's map is the fuse's only when both integrated with the same occupancy and fusion
// settings: verify needs that, or the decisions it checks are made on another map.
void RequireLoopMap(const io::MapLogHeader& log, const map::IntegratorOptions& loop,
                    const fs::path& run_dir) {
  const io::MapLogHeader want = io::MapLogHeader::From(loop);
  auto describe = [](const io::MapLogHeader& h) {
    return "resolution " + std::to_string(h.resolution) + ", fusion " +
           (h.fusion == map::Fusion::kMax ? "max" : "bayes") + ", hit/miss " +
           std::to_string(h.prob_hit) + "/" + std::to_string(h.prob_miss) + ", clamp " +
           std::to_string(h.clamp_min) + ".." + std::to_string(h.clamp_max);
  };
  Require(log == want, (run_dir / "map" / "changes.log").string(), "header",
          "fused with other map options (" + describe(log) + ") than the exploration loop (" +
              describe(want) + "): rerun semexp-fuse with the loop's options to verify");
}

// Re-plans iteration `r` on `visibility`'s map and requires the recorded decision; returns the
// rest of the best branch, which seeds the next plan.
std::vector<View> VerifyDecision(const RecordedIteration& r, const View& current,
                                 const std::vector<View>& reseed, const Rrt& rrt,
                                 const Visibility& visibility, double resolution,
                                 const ExploreOptions& explore, const fs::path& run_dir) {
  const Utility utility = UtilityFromName(explore.utility);
  std::mt19937_64 rng(StreamSeed(explore.seed, static_cast<uint64_t>(r.iteration)));
  const Plan plan =
      rrt.Grow(current, reseed, UtilityGains(visibility, utility, explore.utility_params, resolution),
               explore.utility_params, rng);
  const std::string db_file = (run_dir / "run.db").string();
  const std::string where = "iteration " + std::to_string(r.iteration);
  Require(plan.found && plan.branch.size() >= 2, db_file, where,
          "replay found no view with gain; the run flew one");
  const View& target = plan.nodes[static_cast<size_t>(plan.branch[1])].view;
  auto xyz = [](const View& v) {
    return "(" + std::to_string(v.position_W.x()) + ", " + std::to_string(v.position_W.y()) +
           ", " + std::to_string(v.position_W.z()) + ")";
  };
  Require(target.position_W == r.view.position_W && target.yaw == r.view.yaw &&
              static_cast<int>(plan.nodes.size()) == r.tree_size,
          db_file, where,
          "decision differs: recorded view " + xyz(r.view) + ", replayed " + xyz(target));
  std::vector<View> next;
  for (size_t b = 2; b < plan.branch.size(); ++b) {
    next.push_back(plan.nodes[static_cast<size_t>(plan.branch[b])].view);
  }
  return next;
}

}  // namespace

void RunReplay(const ReplayOptions& options, app::StageContext& ctx) {
  ExploreOptions explore = RecordedExploreOptions(*ctx.db, ctx.run_dir);
  const world::World world = world::LoadWorld(ctx.run_dir / "world.json");
  const LabelSet labels = LabelSet::LoadNamed(world.label_set);
  ResolveInterest(explore, labels);
  explore.integrator.num_classes = static_cast<int>(labels.size());
  const io::Flight flight = io::ReadFlight(ctx.run_dir / "flight");
  const std::vector<RecordedIteration> recorded = RecordedIterations(*ctx.db);
  Require(!recorded.empty(), (ctx.run_dir / "run.db").string(), "iterations",
          "no planner iterations recorded");
  const bool verify = options.mode == ReplayMode::kVerify;

  // The maps the loop planned on, from the fuse's map-state log.
  RunMapStates states(ctx.run_dir, flight);
  if (verify) RequireLoopMap(states.header(), explore.integrator, ctx.run_dir);
  const map::SemanticOcTree& tree = states.tree();
  const Rrt rrt(tree, world.bounds, explore.planner);
  // The planner's copy of the map, built once and updated with each frame's changes.
  Visibility visibility(tree, world.bounds, explore.view, explore.evaluator, {}, explore.threads);
  const RunMapStates::OnFrame update = [&visibility](const std::vector<map::NodeChange>& c) {
    visibility.Update(c);
  };
  std::vector<Score> scores;
  View current = PlanningStart(explore, {world.start_position, world.start_yaw});
  std::vector<View> reseed;
  Progress progress("replay", recorded.size(), ctx.progress);
  for (const RecordedIteration& r : recorded) {
    states.AdvanceBefore(r.iteration, update);  // every frame of the earlier iterations
    if (verify) {
      reseed = VerifyDecision(r, current, reseed, rrt, visibility, tree.getResolution(), explore,
                              ctx.run_dir);
    } else {
      ScoreCandidates(*ctx.db, r.iteration, visibility, explore.utility_params,
                      tree.getResolution(), scores);
    }
    current = r.view;
    progress.Tick();
  }
  progress.Done();
  // The rest of the log too: a log that does not end with the flight is an error, not a result.
  states.AdvanceThrough(std::numeric_limits<int>::max());
  states.RequireEnd();
  ctx.run->AddArtifact(db::Role::kIn, ctx.run_dir / "map" / "changes.log");
  if (!verify) WriteScores(*ctx.db, ctx.run->id(), scores);
  ctx.Log(app::ChoiceName(kModeNames, options.mode) + ": " + std::to_string(recorded.size()) +
          " iterations " +
          (verify ? "reproduced" : "scored with all utilities"));
}

}  // namespace semexp::stages
