# The authors'-code variants beside the paper's (seed-code notes): SVV/SVOI divided by the visible
# count, occlusion-aware entropy at p = 0.5, free space carved to 3 m, far points ignored.
format: semexp-experiment/1
name: compat
world: data/worlds/paper_house.json
seeds: [1]
stages:
  explore: {iterations: 120, compat: seed-code}
  segment: {backend: synthetic}
  annotate: {keep_segmentation: false}
  fuse: {fusion: max, compat: seed-code, keep_clouds: false}
  replay: {mode: verify}
  metrics: {}
  render: {}
configurations:
  - {name: volumetric,        explore: {utility: volumetric}}
  - {name: occlusion_aware,   explore: {utility: occlusion_aware}}
  - {name: unobserved_voxels, explore: {utility: unobserved_voxels}}
  - {name: svv,               explore: {utility: svv}}
  - {name: svoi,              explore: {utility: svoi}}
