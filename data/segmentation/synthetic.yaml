# Noise model of semexp-segment --backend synthetic: a seeded stand-in for PSPNet on ADE20K.
# Formulas in schemas/segmentation.md. Every key is required; unknown keys are errors.
#
#   c = clamp(f_dist(r) · f_angle(θ) · f_boundary(b) + noise(x, y), confidence.min, confidence.max)
#
# With these values a wall seen head-on at 1 m gets c ≈ 0.95 and at 4.5 m c ≈ 0.5-0.6 (below the
# paper's 0.7 threshold), so far views need revisiting from closer, as in the paper.
format: semexp-segmentation-noise/1

# Pixel-valued parameters (*_px) are for images this wide and scale with the image width.
reference_width: 640

# f_dist(r) = peak · exp(-falloff · max(0, r - full_range)), r = range camera → point in metres.
distance:
  peak: 0.97        # confidence of a near, head-on view inside a region
  full_range: 1.5   # no loss with distance up to this range (m)
  falloff: 0.18     # per metre beyond full_range: 3 m → 0.74, 4.5 m → 0.57, 5 m → 0.52

# f_angle(θ) = max(floor, cos θ)^exponent, θ = angle between the viewing ray and the surface
# normal (estimated from the back-projected depth): 0° → 1, 60° → 0.76, 80° → 0.50.
angle:
  exponent: 0.4
  floor: 0.05

# f_boundary(b) = 1 - drop · exp(-b / width_px), b = distance in pixels to the nearest pixel
# beside another label (or no data): 0.5 on a boundary, 0.92 at 10 px, ~1 beyond 25 px.
boundary:
  drop: 0.5
  width_px: 6

# Low-frequency additive noise: uniform in ±amplitude on a grid of cell_px, bilinear between
# grid points; drawn anew for every frame.
noise:
  amplitude: 0.05
  cell_px: 64

# Final clamp of c.
confidence:
  min: 0.05
  max: 0.99

# Region-coherent confusions. A region = a connected component of one ground-truth class within
# a cell of a region_px grid. A region whose mean confidence m is below `threshold` takes one of
# its class's partners (chosen by weight) with probability
#   max_probability · min(1, (threshold - m) / (threshold - full)),
# and then reports the partner as rank 1 with the pixel's confidence.
confusion:
  threshold: 0.6
  full: 0.3
  max_probability: 0.5
  region_px: 160

# Ranks 2 and 3 (the true class when confused, else the most plausible partners) get these
# shares of the remaining mass 1 - c, each capped by the rank above; the rest is unassigned.
topk:
  second_share: 0.6
  third_share: 0.25

# Plausible wrong classes per true class (ADE20K names, checked against the label set), with
# relative weights; the heaviest partner is the most plausible. Classes not listed are never
# confused and have no ranks 2-3.
partners:
  wall: {ceiling: 0.4, door: 0.3, column: 0.3}
  floor: {rug: 0.7, earth: 0.3}
  ceiling: {wall: 1.0}
  chair: {armchair: 0.5, swivel chair: 0.3, seat: 0.2}
  armchair: {chair: 0.5, sofa: 0.4, seat: 0.1}
  sofa: {armchair: 0.6, bed: 0.2, seat: 0.2}
  seat: {chair: 0.5, bench: 0.5}
  table: {desk: 0.6, coffee table: 0.3, counter: 0.1}
  desk: {table: 0.7, counter: 0.3}
  coffee table: {table: 0.7, desk: 0.3}
  person: {sculpture: 0.6, apparel: 0.4}
  bookcase: {shelf: 0.6, cabinet: 0.4}
  shelf: {bookcase: 0.6, cabinet: 0.4}
  cabinet: {chest of drawers: 0.5, wardrobe: 0.5}
  vase: {pot: 0.5, bottle: 0.3, flower: 0.2}
  bed: {sofa: 0.6, blanket: 0.4}
  door: {wall: 0.6, screen door: 0.4}
  plant: {tree: 0.6, flower: 0.4}
  lamp: {light: 0.6, sconce: 0.4}
  painting: {poster: 0.6, mirror: 0.4}
  cushion: {pillow: 1.0}
  pillow: {cushion: 1.0}
  rug: {floor: 1.0}
