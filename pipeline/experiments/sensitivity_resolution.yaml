# The map's voxel edge for SVOI (the paper: 0.15 m). Coverage and the object counts are of the
# same house at each resolution; the report draws each metric against it (--sweep
# explore.resolution). 0.10 m has 3.4 times the voxels of 0.15 m and takes longest.
format: semexp-experiment/1
name: sensitivity_resolution
world: data/worlds/paper_house.json
seeds: [1, 2, 3]
stages:
  explore: {iterations: 120, sense_in_flight: true, sense_rate: 1, publish_map: true,
            utility: svoi}
  replay: {mode: verify}
  metrics: {}
  render: {}
report: {sweep: explore.resolution, baseline: svoi_res_15cm}
configurations:
  - {name: svoi_res_10cm, explore: {resolution: 0.10}}
  - {name: svoi_res_15cm, explore: {resolution: 0.15}}   # the paper's
  - {name: svoi_res_20cm, explore: {resolution: 0.20}}
