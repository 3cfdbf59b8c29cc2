#pragma once

// The command-line names of the map's enumerations that semexp-fuse and semexp-explore share; the
// options JSON a run records shows these names.

#include <string>
#include <utility>
#include <vector>

#include "pipeline/map/integrator.h"

namespace semexp::stages {

inline const std::vector<std::pair<std::string, map::Fusion>> kFusionNames = {
    {"max", map::Fusion::kMax}, {"bayes", map::Fusion::kBayes}};

inline const std::vector<std::pair<std::string, map::Compat>> kCompatNames = {
    {"none", map::Compat::kNone}, {"seed-code", map::Compat::kSeedCode}};

}  // namespace semexp::stages
