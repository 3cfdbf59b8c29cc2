#pragma once

#include <cstdint>

#include "pipeline/map/semantic_octree.h"

namespace semexp::map {

// Semantic fusion rules (schemas/options.md). Labels are class id + 1, 0 = none.

// Max fusion (the paper's, after semantic_slam), for one observation (label > 0):
//   voxel unlabelled          → take the observation;
//   same class                → confidence = mean of the two;
//   other class, more confident than the voxel → take it, confidence × penalty;
//   other class, not more confident (ties too)  → keep the voxel's class, its confidence × penalty.
void FuseMax(uint8_t& label, float& confidence, uint8_t observed_label, float observed_confidence,
             float penalty = 0.9F);

// Bayesian fusion over `num_classes` classes: the voxel's top-k (empty = uniform prior) and the
// observation's top-k, each with its unlisted mass spread evenly over the classes it does not
// list; every per-class factor floored at `floor` so that no class is ever ruled out for good;
// multiplied, normalised, truncated to the top k (ties: lower class first).
void FuseBayes(TopK& voxel, const TopK& observed, int num_classes, float floor = 1e-3F);

}  // namespace semexp::map
