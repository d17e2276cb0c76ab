#include "foliate/pipeline/run_folder.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "foliate/core/errors.hpp"
#include "foliate/input/io.hpp"

namespace foliate {

RunFolder read_run_folder(const std::filesystem::path& dir) {
  const auto report_path = dir / "report.json";
  std::ifstream in(report_path);
  if (!in) throw InputUnreadable("cannot open " + report_path.string() + " (is " + dir.string() + " a run folder?)");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(report_path.string() + " is not valid JSON: " + e.what());
  }
  try {
    if (j.at("schema").get<int>() != 1) throw InvalidInput(report_path.string() + ": unsupported report schema");
    RunFolder run;
    run.input = j.at("input").get<std::string>();
    run.backend = j.at("backend").get<std::string>();
    const auto& c = j.at("injection_point");
    run.injection_point = Vec3(c.at(0).get<double>(), c.at(1).get<double>(), c.at(2).get<double>());
    for (const auto& leaf : j.at("leaves")) {
      const auto file = dir / leaf.at("file").get<std::string>();
      if (!std::filesystem::exists(file)) throw InputUnreadable("leaf file " + file.string() + " is missing");
      run.leaves.push_back(read_mesh(file));
      run.volumes.push_back(leaf.at("volume").get<double>());
    }
    if (run.leaves.empty()) throw InvalidInput(report_path.string() + " lists no leaves");
    return run;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(report_path.string() + " lacks a schema-1 field: " + e.what());
  }
}

}  // namespace foliate
