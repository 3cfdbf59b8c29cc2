# The authors'-code variants beside the paper's: every behaviour of their code that departs from
# the paper, bugs included, as `--compat seed-code` turns them on (schemas/utilities.md lists them
# with their sources); sensing in flight as in the paper experiment.
format: semexp-experiment/1
name: compat
world: data/worlds/paper_house.json
seeds: [1]
stages:
  explore: {iterations: 120, compat: seed-code, sense_in_flight: true, sense_rate: 1,
            publish_map: true}  # the authors' map (carve 3 m, far points ignored), published
  replay: {mode: verify}
  metrics: {}
  render: {}
configurations:
  - {name: volumetric,        explore: {utility: volumetric}}
  - {name: occlusion_aware,   explore: {utility: occlusion_aware}}
  - {name: unobserved_voxels, explore: {utility: unobserved_voxels}}
  - {name: svv,               explore: {utility: svv}}
  - {name: svoi,              explore: {utility: svoi}}
