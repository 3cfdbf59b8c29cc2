#pragma once

// The planner log (iterations, candidates, candidate_scores): what explore decided in each
// iteration, every candidate view of its random tree, and replay's scores of those candidates
// under other utilities.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/db/database.h"

namespace semexp::db {

// A view: position in the world frame (m) and yaw (rad).
struct ViewRow {
  double x = 0;
  double y = 0;
  double z = 0;
  double yaw = 0;
  bool operator==(const ViewRow&) const = default;
};

// One row of iterations.
struct IterationRow {
  int iteration = 0;  // 1-based
  ViewRow flown;      // the view flown to
  double gain = 0;    // the best branch's gain
  int tree_size = 0;  // nodes in the random tree
  double plan_seconds = 0;
  double path_length = 0;
  std::string utility;
  std::optional<std::string> termination_reason;  // set on the last iteration only
  bool operator==(const IterationRow&) const = default;
};

// One row of candidates (of the iteration it is listed under).
struct CandidateRow {
  int node = 0;               // 0 = the root (current pose)
  std::optional<int> parent;  // nullopt for the root
  ViewRow view;
  double gain = 0;
  double branch_gain = 0;
  bool chosen = false;  // the best branch's end node
  bool operator==(const CandidateRow&) const = default;
};

// One planning iteration: its row and its tree's nodes, in node order.
struct PlannedIteration {
  IterationRow iteration;
  std::vector<CandidateRow> candidates;
};

// One row of candidate_scores.
struct CandidateScoreRow {
  int iteration = 0;
  int node = 0;
  std::string utility;
  double gain = 0;
  double branch_gain = 0;
  bool chosen = false;  // that utility would pick it
  bool operator==(const CandidateScoreRow&) const = default;
};

// Replaces the planner log (iterations and, by cascade, candidates and candidate_scores) by `log`,
// attributed to `stage_run_id`, in one transaction (a savepoint inside the caller's).
void ReplacePlannerLog(Database& db, int64_t stage_run_id,
                       const std::vector<PlannedIteration>& log);

// Sets the termination reason of `iteration` (no-op when it has no row).
void SetTerminationReason(Database& db, int iteration, const std::string& reason);

// Every iterations row, ascending.
std::vector<IterationRow> ReadIterations(Database& db);

// The candidates of `iteration`, in node order.
std::vector<CandidateRow> ReadCandidates(Database& db, int iteration);

// Replaces candidate_scores by `scores` (a later score of the same iteration, node and utility
// replaces an earlier one), attributed to `stage_run_id`, in one transaction.
void ReplaceCandidateScores(Database& db, int64_t stage_run_id,
                            const std::vector<CandidateScoreRow>& scores);

// Every candidate_scores row, by iteration, node, utility.
std::vector<CandidateScoreRow> ReadCandidateScores(Database& db);

}  // namespace semexp::db
