# SVOI's weights: alpha on unknown voxels, beta = 1 - alpha on semantic voxels of interest (the
# paper fixed alpha 0.3, beta 0.7 and left tuning to future work). The report draws each metric
# against alpha with 95 % intervals over the seeds (--sweep explore.alpha).
format: semexp-experiment/1
name: sensitivity_alpha
world: data/worlds/paper_house.json
seeds: [1, 2, 3]
stages:
  explore: {iterations: 120, sense_in_flight: true, sense_rate: 1, publish_map: true,
            utility: svoi}
  replay: {mode: verify}
  metrics: {}
  render: {}
report: {sweep: explore.alpha, baseline: svoi_alpha_03}   # variants against the paper's alpha
configurations:
  - {name: svoi_alpha_00, explore: {alpha: 0.0, beta: 1.0}}
  - {name: svoi_alpha_01, explore: {alpha: 0.1, beta: 0.9}}
  - {name: svoi_alpha_03, explore: {alpha: 0.3, beta: 0.7}}   # the paper's
  - {name: svoi_alpha_05, explore: {alpha: 0.5, beta: 0.5}}
  - {name: svoi_alpha_07, explore: {alpha: 0.7, beta: 0.3}}
  - {name: svoi_alpha_10, explore: {alpha: 1.0, beta: 0.0}}
