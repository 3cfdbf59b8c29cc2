#include "pipeline/db/planner_log.h"

namespace semexp::db {

void ReplacePlannerLog(Database& db, int64_t stage_run_id,
                       const std::vector<PlannedIteration>& log) {
  Transaction tx(db);
  db.Exec("DELETE FROM iterations");  // cascades to candidates and candidate_scores
  auto iteration = db.Prepare(
      "INSERT INTO iterations (iteration, stage_run_id, x, y, z, yaw, gain, tree_size,"
      " plan_seconds, path_length, utility, termination_reason) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)");
  auto candidate = db.Prepare(
      "INSERT INTO candidates (iteration, node, parent, x, y, z, yaw, gain, branch_gain, chosen,"
      " stage_run_id) VALUES (?,?,?,?,?,?,?,?,?,?,?)");
  for (const PlannedIteration& p : log) {
    const IterationRow& r = p.iteration;
    iteration.Run(r.iteration, stage_run_id, r.flown.x, r.flown.y, r.flown.z, r.flown.yaw, r.gain,
                  r.tree_size, r.plan_seconds, r.path_length, r.utility, r.termination_reason);
    for (const CandidateRow& c : p.candidates) {
      candidate.Run(r.iteration, c.node, c.parent, c.view.x, c.view.y, c.view.z, c.view.yaw, c.gain,
                    c.branch_gain, c.chosen ? 1 : 0, stage_run_id);
    }
  }
  tx.Commit();
}

void SetTerminationReason(Database& db, int iteration, const std::string& reason) {
  db.Prepare("UPDATE iterations SET termination_reason = ? WHERE iteration = ?")
      .Run(reason, iteration);
}

std::vector<IterationRow> ReadIterations(Database& db) {
  auto q = db.Prepare(
      "SELECT iteration, x, y, z, yaw, gain, tree_size, plan_seconds, path_length, utility,"
      " termination_reason FROM iterations ORDER BY iteration");
  std::vector<IterationRow> rows;
  while (q.Step()) {
    IterationRow r;
    r.iteration = static_cast<int>(q.Int64(0));
    r.flown = {q.Double(1), q.Double(2), q.Double(3), q.Double(4)};
    r.gain = q.Double(5);
    r.tree_size = static_cast<int>(q.Int64(6));
    r.plan_seconds = q.Double(7);
    r.path_length = q.Double(8);
    r.utility = q.Text(9);
    if (!q.IsNull(10)) r.termination_reason = q.Text(10);
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<CandidateRow> ReadCandidates(Database& db, int iteration) {
  auto q = db.Prepare(
      "SELECT node, parent, x, y, z, yaw, gain, branch_gain, chosen FROM candidates"
      " WHERE iteration = ? ORDER BY node");
  q.BindAll(iteration);
  std::vector<CandidateRow> rows;
  while (q.Step()) {
    CandidateRow c;
    c.node = static_cast<int>(q.Int64(0));
    if (!q.IsNull(1)) c.parent = static_cast<int>(q.Int64(1));
    c.view = {q.Double(2), q.Double(3), q.Double(4), q.Double(5)};
    c.gain = q.Double(6);
    c.branch_gain = q.Double(7);
    c.chosen = q.Int64(8) != 0;
    rows.push_back(c);
  }
  return rows;
}

void ReplaceCandidateScores(Database& db, int64_t stage_run_id,
                            const std::vector<CandidateScoreRow>& scores) {
  Transaction tx(db);
  db.Exec("DELETE FROM candidate_scores");
  auto insert = db.Prepare(
      "INSERT OR REPLACE INTO candidate_scores (iteration, node, utility, gain, branch_gain,"
      " chosen, stage_run_id) VALUES (?,?,?,?,?,?,?)");
  for (const CandidateScoreRow& s : scores) {
    insert.Run(s.iteration, s.node, s.utility, s.gain, s.branch_gain, s.chosen ? 1 : 0,
               stage_run_id);
  }
  tx.Commit();
}

std::vector<CandidateScoreRow> ReadCandidateScores(Database& db) {
  auto q = db.Prepare(
      "SELECT iteration, node, utility, gain, branch_gain, chosen FROM candidate_scores"
      " ORDER BY iteration, node, utility");
  std::vector<CandidateScoreRow> rows;
  while (q.Step()) {
    rows.push_back({static_cast<int>(q.Int64(0)), static_cast<int>(q.Int64(1)), q.Text(2),
                    q.Double(3), q.Double(4), q.Int64(5) != 0});
  }
  return rows;
}

}  // namespace semexp::db
