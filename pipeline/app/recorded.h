#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "pipeline/db/database.h"

namespace semexp::app {

// The options JSON of the run's last successful `stage`, or nullopt when it never succeeded.
std::optional<nlohmann::json> RecordedOptionsJson(db::Database& database, const std::string& stage);

// Parses a recorded options JSON (OptionsJson's format) with `cli`, the stage's own option set,
// so a later stage reuses exactly the options an earlier one ran with. Keys in `skip` and the
// common options (run, config, quiet, progress) are left out; empty values are left at their
// defaults; `extra` arguments are appended (e.g. a path the run now keeps elsewhere). Throws Error
// naming `db_path` and stage_runs.options_json when they do not parse.
void ParseRecordedOptions(const nlohmann::json& recorded, CLI::App& cli,
                          const std::set<std::string>& skip, const std::filesystem::path& db_path,
                          const std::string& stage, const std::vector<std::string>& extra = {});

}  // namespace semexp::app
