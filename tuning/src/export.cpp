// What `petune export` reads (ExportSource) and the readable JSON writer.
#include "petune/tuning/export.hpp"

#include <filesystem>
#include <sstream>

#include "format.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/tuner.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

void NoPick(const std::optional<std::string>& pick, const std::string& kind) {
  if (pick && *pick != "best")
    throw InputError("--pick", kind + " has one design: 'best' (got '" + *pick + "')");
}

bool IsScalar(const json& j) { return !j.is_array() && !j.is_object(); }

void Write(std::ostringstream& os, const json& j, int indent) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  const std::string close(static_cast<std::size_t>(indent), ' ');
  if (j.is_object()) {
    if (j.empty()) {
      os << "{}";
      return;
    }
    os << "{\n";
    bool first = true;
    for (const auto& [key, value] : j.items()) {
      os << (first ? "" : ",\n") << pad << json(key).dump() << ": ";
      Write(os, value, indent + 2);
      first = false;
    }
    os << "\n" << close << "}";
  } else if (j.is_array()) {
    bool flat = true;
    for (const json& e : j) flat = flat && IsScalar(e);
    if (flat) {  // a vector or one matrix row: one line
      os << "[";
      for (std::size_t k = 0; k < j.size(); ++k) os << (k ? ", " : "") << j[k].dump();
      os << "]";
      return;
    }
    os << "[\n";
    for (std::size_t k = 0; k < j.size(); ++k) {
      os << (k ? ",\n" : "") << pad;
      Write(os, j[k], indent + 2);
    }
    os << "\n" << close << "]";
  } else {
    os << j.dump();
  }
}

}  // namespace

std::string ReadableJson(const json& document) {
  std::ostringstream os;
  Write(os, document, 0);
  os << "\n";
  return os.str();
}

ExportSource LoadExportSource(const std::string& path, const std::optional<std::string>& pick,
                              const std::string& version) {
  const fs::path p(path);
  ExportSource s;
  if (fs::is_directory(p) && fs::exists(p / "front.json")) {
    const json front = io::ReadJsonFile((p / "front.json").string());
    const json& point = PickFrontPoint(front, pick.value_or("knee"));
    s.problem = PointProblemJson(front, point);
    s.provenance = PointProvenance(front, point, version);
    s.what = "point #" + point["id"].dump();
    s.provenance["source"] = "pareto " + p.string() + ", " + s.what;
  } else if (fs::is_directory(p) && fs::exists(p / "best.json") && fs::exists(p / "summary.json")) {
    NoPick(pick, "a tune directory");
    s.problem = io::ReadJsonFile((p / "best.json").string());
    s.provenance = TuneProvenance(io::ReadJsonFile((p / "summary.json").string()), version);
    s.what = "the tuned design";
    s.provenance["source"] = "tune " + p.string() + " (best.json)";
  } else if (fs::is_directory(p) && fs::exists(p / "problem.json")) {
    NoPick(pick, "a simulate directory");
    s.problem = io::ReadJsonFile((p / "problem.json").string());
    s.provenance = {{"petune_version", version}, {"source", "simulate " + p.string()}};
    if (fs::exists(p / "summary.json")) {
      const json summary = io::ReadJsonFile((p / "summary.json").string());
      s.provenance["metrics"] = summary.value("metrics", json::object());
    }
    s.what = "the simulated design";
  } else if (fs::is_regular_file(p)) {
    NoPick(pick, "a problem file");
    s.problem = io::ReadJsonFile(p.string());
    if (!s.problem.is_object() || !s.problem.contains("system"))
      throw InputError("SOURCE", p.string() + ": not a problem file (no 'system' section)");
    s.problem = io::ProblemToJson(io::ParseProblem(s.problem));  // every value explicit
    s.provenance = {{"petune_version", version}, {"source", "problem file " + p.string()}};
    s.what = "the problem file's design";
  } else {
    throw InputError("SOURCE", p.string() +
                                ": not a petune pareto (front.json), tune (best.json, "
                                "summary.json) or simulate (problem.json) output directory, "
                                "nor a problem file");
  }
  io::ParseProblem(s.problem);  // validates: InputError naming the field
  return s;
}

}  // namespace petune::tuning
