#include "pipeline/app/recorded.h"

#include "pipeline/core/error.h"

namespace semexp::app {

std::optional<nlohmann::json> RecordedOptionsJson(db::Database& database,
                                                  const std::string& stage) {
  auto q = database.Prepare(
      "SELECT options_json FROM stage_runs WHERE stage = ? AND status = 'ok' "
      "ORDER BY id DESC LIMIT 1");
  q.BindAll(stage);
  if (!q.Step()) return std::nullopt;
  try {
    return nlohmann::json::parse(q.Text(0));
  } catch (const nlohmann::json::exception& e) {
    throw Error(database.path().string(), "stage_runs.options_json",
                "recorded " + stage + " options are not JSON: " + e.what());
  }
}

void ParseRecordedOptions(const nlohmann::json& recorded, CLI::App& cli,
                          const std::set<std::string>& skip, const std::filesystem::path& db_path,
                          const std::string& stage, const std::vector<std::string>& extra) {
  static const std::set<std::string> kCommon = {"run", "config", "quiet", "progress"};
  std::vector<std::string> args = {"semexp-" + stage};
  try {
    for (const auto& [key, value] : recorded.items()) {
      if (kCommon.count(key) != 0 || skip.count(key) != 0) continue;
      if (value.is_array()) {
        if (value.empty()) continue;
        args.push_back("--" + key);
        for (const auto& v : value) args.push_back(v.get<std::string>());
      } else if (!value.get<std::string>().empty()) {
        args.push_back("--" + key);
        args.push_back(value.get<std::string>());
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(db_path.string(), "stage_runs.options_json",
                "recorded " + stage + " options: expected strings: " + e.what());
  }
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  argv.reserve(args.size());
  for (auto& a : args) argv.push_back(a.data());
  try {
    cli.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    throw Error(db_path.string(), "stage_runs.options_json",
                "recorded " + stage + " options do not parse: " + e.what());
  }
}

}  // namespace semexp::app
