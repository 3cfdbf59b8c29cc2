# Why pure entropy covers so much more of the house here than in the paper (76.6 % over ten seeds
# against 54.4 %): one factor changed at a time against the paper setting. The report's variant
# table pairs each with the baseline by seed.
#   carve_range 3     the authors' map carved free space only to 3 m (their raycast_range)
#   sense_in_flight   frames only at the reached viewpoints, none along the flown edge
#   lambda 0.5        the branch gain discounted by exp(-0.5 d) (configured, unused by the authors)
#   min_nodes 50      the RRT grows 50 nodes before it may stop, not 15
format: semexp-experiment/1
name: ablation_entropy
world: data/worlds/paper_house.json
seeds: [1, 2, 3, 4, 5, 6]           # six: the least for a paired sign-flip p < 0.05
stages:
  explore: {iterations: 120, sense_in_flight: true, sense_rate: 1, publish_map: true,
            utility: pure_entropy}
  replay: {mode: verify}
  metrics: {}
  render: {}
configurations:
  - {name: pure_entropy}
  - {name: pure_entropy_carve_3m,   explore: {carve_range: 3}}
  - {name: pure_entropy_no_flight,  explore: {sense_in_flight: false}}
  - {name: pure_entropy_lambda_05, explore: {lambda: 0.5}}
  - {name: pure_entropy_nodes_50,   explore: {min_nodes: 50}}
