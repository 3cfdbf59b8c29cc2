#include "pipeline/db/metrics.h"

#include <map>

namespace semexp::db {
namespace {

IterationMetricsRow IterationFrom(const Statement& q) {
  IterationMetricsRow r;
  r.iteration = static_cast<int>(q.Int64(0));
  r.coverage_bounds = q.Double(1);
  r.coverage_observable = q.Double(2);
  r.free = q.Int64(3);
  r.occupied_unlabelled = q.Int64(4);
  r.occupied_low_conf = q.Int64(5);
  r.occupied_high_conf = q.Int64(6);
  r.unknown = q.Int64(7);
  if (!q.IsNull(8)) r.label_accuracy = q.Double(8);
  if (!q.IsNull(9)) r.coverage_box = q.Double(9);
  if (!q.IsNull(10)) r.ece = q.Double(10);
  return r;
}

ClassMetricsRow ClassFrom(const Statement& q) {
  ClassMetricsRow r;
  r.iteration = static_cast<int>(q.Int64(0));
  r.class_id = static_cast<int>(q.Int64(1));
  r.occupied_voxels = q.Int64(2);
  if (!q.IsNull(3)) r.iou = q.Double(3);
  return r;
}

ObjectMetricsRow ObjectMetricsFrom(const Statement& q, int first) {
  ObjectMetricsRow r;
  r.iteration = static_cast<int>(q.Int64(first));
  r.object_id = q.Int64(first + 1);
  r.surface_voxels = q.Int64(first + 2);
  r.occupied_with_class = q.Int64(first + 3);
  r.detected = q.Int64(first + 4) != 0;
  r.sufficiently_labelled = q.Int64(first + 5) != 0;
  return r;
}

}  // namespace

namespace {

// iteration_metrics rows, each followed by its iteration's class_metrics and object_metrics rows
// (in the order given); rows of an iteration without its iteration_metrics row last, where the
// foreign key refuses them.
void InsertIterations(Database& db, int64_t stage_run_id, const MetricsTables& tables) {
  auto it = db.Prepare(
      "INSERT INTO iteration_metrics (iteration, coverage_bounds, coverage_observable, free,"
      " occupied_unlabelled, occupied_low_conf, occupied_high_conf, unknown, label_accuracy,"
      " coverage_box, ece, stage_run_id) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)");
  auto cl = db.Prepare(
      "INSERT INTO class_metrics (iteration, class_id, occupied_voxels, iou, stage_run_id)"
      " VALUES (?,?,?,?,?)");
  auto ob = db.Prepare(
      "INSERT INTO object_metrics (iteration, object_id, surface_voxels, occupied_with_class,"
      " detected, sufficiently_labelled, stage_run_id) VALUES (?,?,?,?,?,?,?)");
  auto insert_class = [&](const ClassMetricsRow& c) {
    cl.Run(c.iteration, c.class_id, c.occupied_voxels, c.iou, stage_run_id);
  };
  auto insert_object = [&](const ObjectMetricsRow& o) {
    ob.Run(o.iteration, o.object_id, o.surface_voxels, o.occupied_with_class, o.detected ? 1 : 0,
           o.sufficiently_labelled ? 1 : 0, stage_run_id);
  };
  std::map<int, std::vector<const ClassMetricsRow*>> classes;
  for (const ClassMetricsRow& c : tables.classes) classes[c.iteration].push_back(&c);
  std::map<int, std::vector<const ObjectMetricsRow*>> objects;
  for (const ObjectMetricsRow& o : tables.object_rows) objects[o.iteration].push_back(&o);
  for (const IterationMetricsRow& r : tables.iterations) {
    it.Run(r.iteration, r.coverage_bounds, r.coverage_observable, r.free, r.occupied_unlabelled,
           r.occupied_low_conf, r.occupied_high_conf, r.unknown, r.label_accuracy, r.coverage_box,
           r.ece, stage_run_id);
    for (const ClassMetricsRow* c : classes[r.iteration]) insert_class(*c);
    for (const ObjectMetricsRow* o : objects[r.iteration]) insert_object(*o);
    classes.erase(r.iteration);
    objects.erase(r.iteration);
  }
  for (const auto& [iteration, rows] : classes) {
    for (const ClassMetricsRow* c : rows) insert_class(*c);
  }
  for (const auto& [iteration, rows] : objects) {
    for (const ObjectMetricsRow* o : rows) insert_object(*o);
  }
}

// The final map's calibration bins and sufficiency grid.
void InsertFinal(Database& db, int64_t stage_run_id, const MetricsTables& tables) {
  auto bin = db.Prepare(
      "INSERT INTO calibration_bins (bin, voxels, confidence_sum, correct, stage_run_id)"
      " VALUES (?,?,?,?,?)");
  for (const CalibrationBinRow& b : tables.calibration) {
    bin.Run(b.bin, b.voxels, b.confidence_sum, b.correct, stage_run_id);
  }
  auto cell = db.Prepare(
      "INSERT INTO sufficiency_grid (confidence_threshold, visits_threshold,"
      " sufficiently_labelled, stage_run_id) VALUES (?,?,?,?)");
  for (const SufficiencyRow& c : tables.sufficiency) {
    cell.Run(c.confidence_threshold, c.visits_threshold, c.sufficiently_labelled, stage_run_id);
  }
}

}  // namespace

void ReplaceMetrics(Database& db, int64_t stage_run_id, const MetricsTables& tables) {
  Transaction tx(db);
  db.Exec(
      "DELETE FROM object_metrics; DELETE FROM class_metrics; DELETE FROM iteration_metrics;"
      " DELETE FROM objects; DELETE FROM calibration_bins; DELETE FROM sufficiency_grid;");
  auto object = db.Prepare(
      "INSERT INTO objects (id, name, class_id, class_name, surface_voxels, stage_run_id)"
      " VALUES (?,?,?,?,?,?)");
  for (const ObjectRow& o : tables.objects) {
    object.Run(o.id, o.name, o.class_id, o.class_name, o.surface_voxels, stage_run_id);
  }
  InsertIterations(db, stage_run_id, tables);
  InsertFinal(db, stage_run_id, tables);
  tx.Commit();
}

std::vector<CalibrationBinRow> ReadCalibration(Database& db) {
  auto q = db.Prepare(
      "SELECT bin, voxels, confidence_sum, correct FROM calibration_bins ORDER BY bin");
  std::vector<CalibrationBinRow> rows;
  while (q.Step()) {
    rows.push_back({static_cast<int>(q.Int64(0)), q.Int64(1), q.Double(2), q.Int64(3)});
  }
  return rows;
}

std::vector<SufficiencyRow> ReadSufficiency(Database& db) {
  auto q = db.Prepare(
      "SELECT confidence_threshold, visits_threshold, sufficiently_labelled FROM sufficiency_grid"
      " ORDER BY confidence_threshold, visits_threshold");
  std::vector<SufficiencyRow> rows;
  while (q.Step()) rows.push_back({q.Double(0), static_cast<int>(q.Int64(1)), q.Int64(2)});
  return rows;
}

MetricsTables ReadMetrics(Database& db) {
  MetricsTables t;
  auto o =
      db.Prepare("SELECT id, name, class_id, class_name, surface_voxels FROM objects ORDER BY id");
  while (o.Step()) {
    t.objects.push_back(
        {o.Int64(0), o.Text(1), static_cast<int>(o.Int64(2)), o.Text(3), o.Int64(4)});
  }
  t.iterations = ReadIterationMetrics(db);
  auto cl = db.Prepare(
      "SELECT iteration, class_id, occupied_voxels, iou FROM class_metrics"
      " ORDER BY iteration, class_id");
  while (cl.Step()) t.classes.push_back(ClassFrom(cl));
  auto ob = db.Prepare(
      "SELECT iteration, object_id, surface_voxels, occupied_with_class, detected,"
      " sufficiently_labelled FROM object_metrics ORDER BY iteration, object_id");
  while (ob.Step()) t.object_rows.push_back(ObjectMetricsFrom(ob, 0));
  t.calibration = ReadCalibration(db);
  t.sufficiency = ReadSufficiency(db);
  return t;
}

std::vector<IterationMetricsRow> ReadIterationMetrics(Database& db) {
  auto q = db.Prepare(
      "SELECT iteration, coverage_bounds, coverage_observable, free, occupied_unlabelled,"
      " occupied_low_conf, occupied_high_conf, unknown, label_accuracy, coverage_box, ece"
      " FROM iteration_metrics"
      " ORDER BY iteration");
  std::vector<IterationMetricsRow> rows;
  while (q.Step()) rows.push_back(IterationFrom(q));
  return rows;
}

std::vector<ClassMetricsRow> ReadClassMetrics(Database& db, ClassRows which) {
  auto q = db.Prepare(
      which == ClassRows::kAll
          ? "SELECT iteration, class_id, occupied_voxels, iou FROM class_metrics"
            " ORDER BY class_id, iteration"
          : "SELECT iteration, class_id, occupied_voxels, iou FROM class_metrics WHERE class_id IN"
            " (SELECT class_id FROM class_metrics WHERE occupied_voxels > 0)"
            " ORDER BY class_id, iteration");
  std::vector<ClassMetricsRow> rows;
  while (q.Step()) rows.push_back(ClassFrom(q));
  return rows;
}

std::vector<NamedObjectMetrics> ReadObjectMetricsAt(Database& db, int iteration) {
  auto q = db.Prepare(
      "SELECT o.name, o.class_name, m.iteration, m.object_id, m.surface_voxels,"
      " m.occupied_with_class, m.detected, m.sufficiently_labelled FROM object_metrics m"
      " JOIN objects o ON o.id = m.object_id WHERE m.iteration = ? ORDER BY o.id");
  q.BindAll(static_cast<int64_t>(iteration));
  std::vector<NamedObjectMetrics> rows;
  while (q.Step()) rows.push_back({q.Text(0), q.Text(1), ObjectMetricsFrom(q, 2)});
  return rows;
}

std::optional<std::string> MetricsRunOptionsJson(Database& db) {
  auto q = db.Prepare(
      "SELECT options_json FROM stage_runs WHERE id ="
      " (SELECT stage_run_id FROM iteration_metrics ORDER BY iteration LIMIT 1)");
  if (!q.Step()) return std::nullopt;
  return q.Text(0);
}

}  // namespace semexp::db
