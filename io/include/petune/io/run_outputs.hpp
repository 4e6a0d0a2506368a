// The outputs of petune's runs read back (docs/deploy.md, docs/pareto.md):
// the design a simulate, tune or pareto directory (or a problem file) holds,
// with its provenance; front points picked by id, knee or best metric; and
// the readable JSON the exports write.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace petune::io {

// What `petune export` reads: a pareto directory (front.json; `pick` =
// knee, best:METRIC or an id), a tune directory (best.json, summary.json;
// pick = best), a simulate output directory (problem.json, summary.json), or
// a problem file (e.g. the output of `petune design`). Throws InputError
// naming "SOURCE" or "--pick" when the source is not one of these.
struct ExportSource {
  nlohmann::json problem;     // a complete problem file
  nlohmann::json provenance;  // petune_version, source, metrics, certificate margins, ...
  std::string what;           // e.g. "point #12", "the tuned design"
};
ExportSource LoadExportSource(const std::string& path, const std::optional<std::string>& pick,
                              const std::string& version);

// JSON with two-space indentation where arrays of numbers stay on one line:
// a matrix is one row per line.
std::string ReadableJson(const nlohmann::json& document);

// The front point of a pareto directory's front.json that `pick` names: "knee",
// "best:METRIC" or a point id. Throws InputError naming "--pick" or "front.json".
const nlohmann::json& PickFrontPoint(const nlohmann::json& front, const std::string& pick);
// A front point as a complete problem file, and its provenance.
nlohmann::json PointProblemJson(const nlohmann::json& front, const nlohmann::json& point);
nlohmann::json PointProvenance(const nlohmann::json& front, const nlohmann::json& point,
                               const std::string& version);
// The provenance of a tune directory's best design, from its summary.json.
nlohmann::json TuneProvenance(const nlohmann::json& summary, const std::string& version);

// The certificate entries of a metrics object (margin_T, margin_Ts, ...,
// certified: the metric table's certificate rows).
nlohmann::json CertificateMargins(const nlohmann::json& metrics);

}  // namespace petune::io
