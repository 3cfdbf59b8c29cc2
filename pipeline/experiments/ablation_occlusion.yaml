# Why occlusion aware detects fewer objects here than in the paper (5.7 of 11 over ten seeds
# against 8, at about the paper's coverage): one factor changed at a time against the paper
# setting. The detection threshold is not among them: the report's detection table re-applies it
# to the same maps (occlusion aware detects 5.7 objects at 1 voxel as at 3), so the missed
# objects are never seen at all.
#   carve_range 3     the authors' map carved free space only to 3 m (their raycast_range)
#   lambda 0.5        the branch gain discounted by exp(-0.5 d) (configured, unused by the authors)
#   min_nodes 50      the RRT grows 50 nodes before it may stop, not 15
format: semexp-experiment/1
name: ablation_occlusion
world: data/worlds/paper_house.json
seeds: [1, 2, 3, 4, 5, 6]           # six: the least for a paired sign-flip p < 0.05
stages:
  explore: {iterations: 120, sense_in_flight: true, sense_rate: 1, publish_map: true,
            utility: occlusion_aware}
  replay: {mode: verify}
  metrics: {}
  render: {}
configurations:
  - {name: occlusion_aware}
  - {name: occlusion_aware_carve_3m,   explore: {carve_range: 3}}
  - {name: occlusion_aware_lambda_05,  explore: {lambda: 0.5}}
  - {name: occlusion_aware_nodes_50,   explore: {min_nodes: 50}}
