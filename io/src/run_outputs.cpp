// What `petune export` reads (ExportSource) and the readable JSON writer.
#include "petune/io/run_outputs.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

// FNV-1a, 64 bits: enough to tell one run's file from another's.
std::string FileHash(const fs::path& file, std::uintmax_t* bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), "cannot read it");
  std::uint64_t hash = 14695981039346656037ULL;
  std::uintmax_t size = 0;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    const std::streamsize n = in.gcount();
    for (std::streamsize k = 0; k < n; ++k) {
      hash ^= static_cast<unsigned char>(buffer[k]);
      hash *= 1099511628211ULL;
    }
    size += static_cast<std::uintmax_t>(n);
  }
  *bytes = size;
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace

const std::vector<std::string>& RunOutputFiles() {
  static const std::vector<std::string> files = {kOutputManifest, "best.json",       "history.csv",
                                                 "summary.json",  "report.md",       "front.json",
                                                 "front.csv",     "hypervolume.csv", "units.json",
                                                 "report.html",   "evaluations.csv"};
  return files;
}

void RemoveRunOutputs(const std::string& dir) {
  const auto remove = [&](const fs::path& file) {
    std::error_code ec;
    fs::remove(file, ec);
    if (ec) throw Error("cannot remove the previous run's " + file.string() + ": " + ec.message());
  };
  // The manifest first: a kill part-way leaves no record claiming the rest.
  for (const std::string& name : RunOutputFiles()) remove(fs::path(dir) / name);
  RemoveLeftovers(dir);
}

void RemoveLeftovers(const std::string& dir) {
  const auto remove = [&](const fs::path& file) {
    std::error_code ec;
    fs::remove(file, ec);
    if (ec) throw Error("cannot remove " + file.string() + ": " + ec.message());
  };
  // What a killed writer left: FILE.tmp-XXXXXX of an output or of the lock,
  // run.sqlite.new-XXXXXX (and its -journal), or an older petune's
  // FILE.tmp-PID; nothing else of the directory is touched.
  std::vector<std::string> leftovers = {"run.sqlite.new-", ".petune-lock.tmp-"};
  for (const std::string& name : RunOutputFiles()) leftovers.push_back(name + kTemporarySuffix);
  std::vector<fs::path> stale;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    for (const std::string& prefix : leftovers)
      if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0)
        stale.push_back(entry.path());
  }
  for (const fs::path& file : stale) remove(file);
}

void BeginRunOutputs(const std::string& dir, const std::string& command) {
  RemoveLeftovers(dir);
  const json manifest = {{"format", "petune-outputs-1"}, {"command", command}, {"complete", false}};
  WriteFileAtomically((fs::path(dir) / kOutputManifest).string(), manifest.dump(2) + "\n");
}

void FinishRunOutputs(const std::string& dir, const std::string& command,
                      const std::vector<std::string>& files) {
  json listed = json::object();
  for (const std::string& name : files) {
    std::uintmax_t bytes = 0;
    const std::string hash = FileHash(fs::path(dir) / name, &bytes);
    listed[name] = {{"bytes", bytes}, {"fnv1a64", hash}};
  }
  const json manifest = {
      {"format", "petune-outputs-1"}, {"command", command}, {"complete", true}, {"files", listed}};
  WriteFileAtomically((fs::path(dir) / kOutputManifest).string(), manifest.dump(2) + "\n");
}

std::string CheckRunOutputs(const std::string& dir, const std::string& except) {
  const fs::path manifest_path = fs::path(dir) / kOutputManifest;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(manifest_path, ec))) return "";
  const json manifest = ReadJsonFile(manifest_path.string());
  const auto again = [&](const std::string& command) {
    return std::string("; write them again with the same `petune ") + command + " ... --out " +
           dir + " --resume`";
  };
  const std::string command = manifest.is_object() && manifest.value("command", json()).is_string()
                                  ? manifest["command"].get<std::string>()
                                  : "";
  if (!manifest.is_object() || manifest.value("format", json()) != "petune-outputs-1" ||
      command.empty())
    throw InputError(dir, std::string(kOutputManifest) + " is not a petune output record");
  if (manifest.value("complete", json()) != true)
    throw InputError(dir, "its outputs are incomplete: the " + command +
                              " run was stopped while it wrote them" + again(command));
  const json& files = manifest.value("files", json::object());
  if (!files.is_object())
    throw InputError(dir, std::string(kOutputManifest) + " is not a petune output record");
  for (const auto& [name, record] : files.items()) {
    if (name == except) continue;
    const fs::path file = fs::path(dir) / name;
    std::uintmax_t bytes = 0;
    const bool present = fs::is_regular_file(file, ec);
    const std::string hash = present ? FileHash(file, &bytes) : "";
    if (!present || !record.is_object() || record.value("bytes", json()) != bytes ||
        record.value("fnv1a64", json()) != hash)
      throw InputError(dir, name + (present ? " is not the file" : " is missing from the set") +
                                " the " + command + " run wrote (" + kOutputManifest +
                                " records its outputs)" + again(command));
  }
  return command;
}

std::vector<std::string> RunOutputSet(const std::string& dir, const std::string& except) {
  if (CheckRunOutputs(dir, except).empty()) return {};
  const json manifest = ReadJsonFile((fs::path(dir) / kOutputManifest).string());
  std::vector<std::string> names;
  const json& files = manifest.at("files");  // checked: an object
  for (auto it = files.begin(); it != files.end(); ++it) names.push_back(it.key());
  return names;
}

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
  // A complete set says which run wrote it (a tune into a former pareto
  // directory is a tune directory); an incomplete one is refused.
  const std::string run = fs::is_directory(p) ? CheckRunOutputs(p.string()) : "";
  if (fs::is_directory(p) && run != "tune" && fs::exists(p / "front.json")) {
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
