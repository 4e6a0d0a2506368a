// The outputs of petune's runs read back (docs/deploy.md, docs/pareto.md):
// the design a simulate, tune or pareto directory (or a problem file) holds,
// with its provenance; front points picked by id, knee or best metric; and
// the readable JSON the exports write.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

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

// A run directory's outputs as one set (docs/failure-modes.md): DIR/outputs.json
// is rewritten "incomplete" before the first output is replaced and
// "complete", with each file's size and hash, after the last; readers
// (export, plot) refuse a set that is incomplete or differs from its record,
// so a run killed while it writes its outputs never passes off a mix of two
// runs' files as one.
inline constexpr const char* kOutputManifest = "outputs.json";
// Every file a tune or pareto run writes beside its journal (the manifest
// included): a new run removes them all, whichever command wrote them.
const std::vector<std::string>& RunOutputFiles();
// Removes RunOutputFiles() and the temporaries a killed writer left
// (FILE.tmp-XXXXXX, run.sqlite.new-XXXXXX). Throws Error naming the file.
void RemoveRunOutputs(const std::string& dir);
// Only the temporaries (BeginRunOutputs removes them too: a resumed run).
void RemoveLeftovers(const std::string& dir);
void BeginRunOutputs(const std::string& dir, const std::string& command);
void FinishRunOutputs(const std::string& dir, const std::string& command,
                      const std::vector<std::string>& files);
// The command whose complete outputs `dir` holds ("tune", "pareto"); "" when
// it has no manifest (not a run directory, or written before petune kept
// one). Throws InputError(dir) when the set is incomplete or a file differs;
// a file named `except` may differ (the page `petune report` writes again).
std::string CheckRunOutputs(const std::string& dir, const std::string& except = "");
// The files of `dir`'s complete set (checked as CheckRunOutputs does; none
// without a manifest), e.g. to record the set again with one file replaced.
std::vector<std::string> RunOutputSet(const std::string& dir, const std::string& except = "");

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
