format: semexp-flight/1
camera: {width: 4, height: 3, fx: 2.5, fy: 2.5, cx: 2, cy: 1.5,
         depth_scale: 5000, min_range: 0.3, max_range: 5.0}
label_set: ade20k150
iterations: iterations.txt
world: paper_house
