#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace semexp::app {

// A CLI11 config reader for `--config FILE.yaml`: a YAML mapping whose keys are the stage's long
// option names (dashes or underscores); sequences give repeated values. Values given on the command
// line win over the file, as CLI11 does for any config file.
std::shared_ptr<CLI::Config> MakeYamlConfig();

// The effective value of every option of `app` (command line, config file or default), keyed by
// long name: the options JSON recorded with each stage run.
nlohmann::json OptionsJson(const CLI::App& app);

// argv joined with shell quoting, as recorded in run.db.
std::string JoinCommandLine(int argc, char** argv);

}  // namespace semexp::app
