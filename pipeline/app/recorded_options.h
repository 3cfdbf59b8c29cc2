#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "pipeline/db/database.h"

namespace semexp::app {

// What one stage run recorded about its options.
struct RecordedOptions {
  int64_t stage_run_id = 0;  // stage_runs.id
  nlohmann::json options;    // stage_runs.options_json (OptionsJson's format), parsed
};

// "stage_runs ID options_json": the field errors about `recorded` name.
std::string OptionsField(const RecordedOptions& recorded);

// The options of the run's last successful `stage`, or nullopt when it never succeeded.
std::optional<RecordedOptions> RecordedOptionsJson(db::Database& database, const std::string& stage);

// Parses recorded options with `cli`, the stage's own option set (its Add<Stage>Options), so a
// later stage reuses exactly the options an earlier one ran with. Strict: every option `cli`
// declares must be recorded and every recorded key must be one `cli` declares, except the
// options every stage has (run, config, quiet, progress, help, version), which are not the
// stage's and are ignored, and options the stage gained later whose absence means one known value
// (recorded_options.cc lists them: explore --map-fusion, loop). Empty values are left at their defaults; a key in `replace` is required
// like any other but parsed with the given value instead (e.g. a path the run now keeps
// elsewhere). Throws Error(db_path, "stage_runs ID options_json", ...) naming the first missing
// ("missing option --x") or unknown ("unknown option --y (renamed?)") key, or what does not
// parse.
void ParseRecordedOptions(const RecordedOptions& recorded, CLI::App& cli,
                          const std::filesystem::path& db_path, const std::string& stage,
                          const std::map<std::string, std::string>& replace = {});

}  // namespace semexp::app
