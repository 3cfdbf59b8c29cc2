// semexp-fuse: annotated clouds → the semantic OctoMap, snapshots and voxel history (DESIGN §3).
#include "pipeline/app/stage.h"
#include "pipeline/map/fuse.h"

int main(int argc, char** argv) {
  semexp::map::FuseOptions opts;
  semexp::map::IntegratorOptions& o = opts.integrator;
  semexp::app::Stage stage("fuse",
                           "Fuse RUN/clouds into the semantic OctoMap RUN/map/map.ot "
                           "(+ map.bt, map_color.ot, snapshots/) in frame order.");
  CLI::App& cli = stage.cli();
  cli.add_option("--fusion", opts.fusion, "Semantic fusion: max | bayes")
      ->check(CLI::IsMember({"max", "bayes"}));
  cli.add_option("--resolution", o.resolution, "Voxel edge in metres");
  cli.add_option("--prob-hit", o.prob_hit, "Occupancy update of a surface voxel");
  cli.add_option("--prob-miss", o.prob_miss, "Occupancy update of a voxel a ray passes");
  cli.add_option("--clamp-min", o.clamp_min, "Lower occupancy clamp");
  cli.add_option("--clamp-max", o.clamp_max, "Upper occupancy clamp");
  cli.add_option("--occupancy-threshold", o.occupancy_threshold, "Occupied above this probability");
  cli.add_option("--max-range", o.max_range, "Points farther than this (m) are not surfaces");
  cli.add_option("--carve-range", o.carve_range, "Free space is carved up to this distance (m)");
  cli.add_option("--carve-far-points", o.carve_far_points,
                 "Rays of points beyond max-range carve free space (true|false)");
  cli.add_option("--max-penalty", o.max_penalty, "Max fusion: confidence factor on disagreement");
  cli.add_option("--bayes-floor", o.bayes_floor, "Bayes fusion: smallest per-class factor");
  cli.add_option("--snapshot-every", opts.snapshot_every,
                 "Snapshot every N iterations (and after the last)");
  cli.add_option("--history", opts.history, "Record voxel updates in run.db (true|false)");
  cli.add_option("--compat", opts.compat,
                 "none | seed-code (the authors' map: carve 3 m, far points ignored)")
      ->check(CLI::IsMember({"none", "seed-code"}));
  return stage.Main(
      argc, argv, [&] { opts.Check(); },
      [&](semexp::app::StageContext& ctx) { semexp::map::Fuse(opts, ctx); });
}
