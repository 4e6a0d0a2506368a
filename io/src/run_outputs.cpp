// What `petune export` reads (ExportSource) and the readable JSON writer.
#include "petune/io/run_outputs.hpp"

#include <filesystem>
#include <sstream>

#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/io/internal/files.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::io {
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
    const json front = ReadJsonFile((p / "front.json").string());
    const json& point = PickFrontPoint(front, pick.value_or("knee"));
    s.problem = PointProblemJson(front, point);
    s.provenance = PointProvenance(front, point, version);
    s.what = "point #" + point["id"].dump();
    s.provenance["source"] = "pareto " + p.string() + ", " + s.what;
  } else if (fs::is_directory(p) && fs::exists(p / "best.json") && fs::exists(p / "summary.json")) {
    NoPick(pick, "a tune directory");
    s.problem = ReadJsonFile((p / "best.json").string());
    s.provenance = TuneProvenance(ReadJsonFile((p / "summary.json").string()), version);
    s.what = "the tuned design";
    s.provenance["source"] = "tune " + p.string() + " (best.json)";
  } else if (fs::is_directory(p) && fs::exists(p / "problem.json")) {
    NoPick(pick, "a simulate directory");
    s.problem = ReadJsonFile((p / "problem.json").string());
    s.provenance = {{"petune_version", version}, {"source", "simulate " + p.string()}};
    if (fs::exists(p / "summary.json")) {
      const json summary = ReadJsonFile((p / "summary.json").string());
      s.provenance["metrics"] = summary.value("metrics", json::object());
    }
    s.what = "the simulated design";
  } else if (fs::is_regular_file(p)) {
    NoPick(pick, "a problem file");
    s.problem = ReadJsonFile(p.string());
    if (!s.problem.is_object() || !s.problem.contains("system"))
      throw InputError("SOURCE", p.string() + ": not a problem file (no 'system' section)");
    s.problem = ProblemToJson(ParseProblem(s.problem));  // every value explicit
    s.provenance = {{"petune_version", version}, {"source", "problem file " + p.string()}};
    s.what = "the problem file's design";
  } else {
    throw InputError("SOURCE", p.string() +
                                   ": not a petune pareto (front.json), tune (best.json, "
                                   "summary.json) or simulate (problem.json) output directory, "
                                   "nor a problem file");
  }
  ParseProblem(s.problem);  // validates: InputError naming the field
  return s;
}

const json& PickFrontPoint(const json& front, const std::string& pick) {
  if (!front.contains("points") || !front["points"].is_array() || front["points"].empty())
    throw InputError("front.json", "the front is empty");
  const json& points = front["points"];
  auto by_id = [&](std::int64_t id) -> const json& {
    for (const json& p : points)
      if (p["id"].get<std::int64_t>() == id) return p;
    throw InputError("--pick", "no front point with id " + std::to_string(id));
  };
  if (pick == "knee") {
    if (front["knee"].is_null()) throw InputError("--pick", "the front has no knee");
    return by_id(front["knee"].get<std::int64_t>());
  }
  if (pick.rfind("best:", 0) == 0) {
    const std::string metric = pick.substr(5);
    const json* best = nullptr;
    for (const json& p : points) {
      if (!p["metrics"].contains(metric))
        throw InputError("--pick", "unknown metric '" + metric + "'");
      const json& v = p["metrics"][metric];
      if (!v.is_number()) continue;
      if (best == nullptr || v.get<double>() < (*best)["metrics"][metric].get<double>()) best = &p;
    }
    if (best == nullptr) throw InputError("--pick", "no point has a value of '" + metric + "'");
    return *best;
  }
  std::size_t used = 0;
  long long id = 0;
  try {
    id = std::stoll(pick, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != pick.size())
    throw InputError("--pick", "expected knee, best:METRIC or a point id, got '" + pick + "'");
  return by_id(id);
}

json PointProblemJson(const json& front, const json& point) {
  json problem = front["problem"];
  problem["design"] = point["design"];
  return problem;
}

json PointProvenance(const json& front, const json& point, const std::string& version) {
  return {{"petune_version", version},   {"spec_hash", front.value("spec_hash", "")},
          {"seed", front["seed"]},       {"algorithm", front["algorithm"]},
          {"point_id", point["id"]},     {"objectives", point["objectives"]},
          {"metrics", point["metrics"]}, {"certificate_margins", point["margins"]}};
}

nlohmann::json TuneProvenance(const nlohmann::json& summary, const std::string& version) {
  const nlohmann::json metrics = summary.value("best_metrics", nlohmann::json::object());
  return {{"petune_version", version},
          {"spec_hash", summary.value("spec_hash", "")},
          {"seed", summary.value("seed", nlohmann::json())},
          {"method", summary.value("method", "")},
          {"objective", summary.value("objective", nlohmann::json())},
          {"best_index", summary.value("best_index", nlohmann::json())},
          {"metrics", metrics},
          {"certificate_margins", CertificateMargins(metrics)}};
}

json CertificateMargins(const json& metrics) {
  json margins = json::object();
  for (const auto& [k, v] : metrics.items()) {
    const MetricDefinition* d = ParseMetricName(k).definition;
    if (d != nullptr && d->certificate) margins[k] = v;
  }
  return margins;
}

}  // namespace petune::io
