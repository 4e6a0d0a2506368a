// petune pareto's outputs (docs/pareto.md): front.json, front.csv,
// hypervolume.csv, the summary (--json) and report.md, and picking a front
// point for export and plot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "format.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/internal/files.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/space.hpp"

namespace petune::tuning {

using internal::MetricOrNaN;
using internal::MetricsJson;
using internal::NumberOrNull;
using nlohmann::json;

namespace {

using internal::Fmt;
// front.csv and hypervolume.csv: every digit, so that the files round-trip.
std::string Exact(double x) { return internal::FormatNumber(x, "%.17g"); }

// What front.json and the summary (--json) share: the run, its
// hypervolumes (at the reference and at the default rule's point, for
// comparisons across runs), the scope and the knee.
json RunJson(const ParetoSummary& s) {
  json j;
  j["status"] = ParetoStatusName(s.status);
  j["algorithm"] = s.algorithm;
  j["evaluation"] = s.evaluation;
  if (s.lag > 0) j["lag"] = s.lag;
  j["seed"] = s.seed;
  j["objectives"] = s.objective_names;
  j["evaluations"] = s.evaluations;
  j["wall_time"] = s.wall_time;
  j["reference"] = s.reference;
  j["reference_rule"] = s.reference_rule;
  j["hypervolume"] = s.hypervolume.empty() ? 0.0 : s.hypervolume.back().hypervolume;
  j["default_reference"] = s.default_reference;
  j["hypervolume_default_rule"] =
      s.hypervolume.empty() ? 0.0 : s.hypervolume.back().hypervolume_default_rule;
  j["scope"] = s.scope;
  nlohmann::json stages = nlohmann::json::array();
  for (const ParetoStage& st : s.stages)
    stages.push_back({{"name", st.name}, {"first", st.first}, {"end", st.end}});
  j["stages"] = stages;
  j["out_of_scope"] = s.out_of_scope;
  j["pruned"] = s.pruned;
  j["pruned_simulated_time_saved"] = s.pruned_simulated_time_saved;
  j["pruned_wall_time_saved_estimate"] = s.pruned_wall_time_saved;
  j["knee"] = s.knee >= 0 ? json(s.front[static_cast<std::size_t>(s.knee)].id) : json();
  return j;
}

}  // namespace

std::string SpecHash(const json& spec) {
  const std::string text = spec.dump();  // nlohmann objects are key-sorted: canonical
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char b[32];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

namespace {

json PointJson(const ParetoSummary& s, const ParameterSpace& space, const EvaluationRecord& r,
               std::size_t nobj) {
  json p;
  p["id"] = r.index;
  json obj = json::object();
  for (std::size_t k = 0; k < nobj; ++k)
    obj[s.objective_names[k]] = NumberOrNull(r.detail.fitness[k]);
  p["objectives"] = obj;
  json par = json::object();
  const Vector ext = space.External(r.x);
  for (std::size_t k = 0; k < ext.size(); ++k) par[s.variable_names[k]] = NumberOrNull(ext[k]);
  p["parameters"] = par;
  p["x"] = r.x;
  p["status"] = objectives::EvaluationStatusName(r.detail.evaluation.status);
  p["reason"] = r.detail.evaluation.reason;
  p["metrics"] = MetricsJson(r.detail.evaluation.metrics);
  p["margins"] = internal::CertificateMargins(p["metrics"]);
  p["design"] = r.detail.parameters;
  return p;
}

}  // namespace

json FrontJson(const ParetoSummary& s, const TuningSpec& spec) {
  const std::size_t nobj = s.objective_names.size();
  const ParameterSpace space(s.start_problem, spec.parameters);
  json j = RunJson(s);
  j["format"] = "petune-front-1";
  j["spec_hash"] = SpecHash(spec.source);
  j["knee_rule"] =
      "among the front points inside the reference box (all when none is): objectives scaled "
      "to [0,1] over them; the point closest to the ideal (0,...,0)";
  j["baseline"] = {{"objectives", s.baseline_objectives},
                   {"status", objectives::EvaluationStatusName(s.baseline.status)},
                   {"metrics", MetricsJson(s.baseline.metrics)}};
  j["problem"] = io::ProblemToJson(s.start_problem);
  j["spec"] = spec.source;
  json points = json::array();
  for (const ParetoPoint& p : s.front)
    points.push_back(PointJson(s, space, s.history[static_cast<std::size_t>(p.id)], nobj));
  j["points"] = points;
  json initial = json::array();
  for (const auto& [label, point_id] : s.initial_points) {
    const auto id = point_id;  // clang 14 cannot capture a structured binding
    const EvaluationRecord& r = s.history[static_cast<std::size_t>(id)];
    json o = json::object();
    for (std::size_t k = 0; k < nobj && k < r.detail.fitness.size(); ++k)
      o[s.objective_names[k]] = NumberOrNull(r.detail.fitness[k]);
    const bool on_front = std::any_of(s.front.begin(), s.front.end(),
                                      [&](const ParetoPoint& p) { return p.id == id; });
    initial.push_back({{"label", label},
                       {"id", id},
                       {"status", objectives::EvaluationStatusName(r.detail.evaluation.status)},
                       {"objectives", o},
                       {"on_front", on_front}});
  }
  j["initial_designs"] = initial;
  j["notes"] = s.notes;
  json li = json::array();
  for (std::int64_t i : s.least_infeasible)
    li.push_back(PointJson(s, space, s.history[static_cast<std::size_t>(i)], nobj));
  j["least_infeasible"] = li;
  return j;
}

void WriteFrontCsv(const std::string& path, const ParetoSummary& s, const TuningSpec& spec) {
  std::ostringstream out;
  const std::size_t nobj = s.objective_names.size();
  const ParameterSpace space(s.start_problem, spec.parameters);
  const std::vector<std::string> margins{MetricKey(MetricId::kMarginT),
                                         MetricKey(MetricId::kMarginTs)};
  out << "id,knee";
  for (const std::string& n : s.objective_names) out << "," << n;
  for (const std::string& n : s.variable_names) out << "," << n;
  for (const std::string& n : margins) out << "," << n;
  out << "\n";
  for (std::size_t i = 0; i < s.front.size(); ++i) {
    const EvaluationRecord& r = s.history[static_cast<std::size_t>(s.front[i].id)];
    out << r.index << "," << (static_cast<std::int64_t>(i) == s.knee ? 1 : 0);
    for (std::size_t k = 0; k < nobj; ++k) out << "," << Exact(r.detail.fitness[k]);
    for (double v : space.External(r.x)) out << "," << Exact(v);
    for (const std::string& n : margins)
      out << "," << Exact(MetricOrNaN(r.detail.evaluation.metrics, n));
    out << "\n";
  }
  io::WriteFileAtomically(path, out.view());
}

void WriteHypervolumeCsv(const std::string& path, const ParetoSummary& s) {
  std::ostringstream out;
  out << "generation,evaluations,front_size,hypervolume,hypervolume_default_rule\n";
  for (const HypervolumeEntry& e : s.hypervolume)
    out << e.generation << "," << e.evaluations << "," << e.front_size << ","
        << Exact(e.hypervolume) << "," << Exact(e.hypervolume_default_rule) << "\n";
  io::WriteFileAtomically(path, out.view());
}

json ParetoSummaryJson(const ParetoSummary& s) {
  json j = RunJson(s);
  j["format"] = "petune-pareto-summary-1";
  j["replayed"] = s.replayed;
  j["front_size"] = s.front.size();
  j["baseline_objectives"] = s.baseline_objectives;
  json front = json::array();
  for (const ParetoPoint& p : s.front)
    front.push_back({{"id", p.id}, {"objectives", p.objectives}});
  j["front"] = front;
  j["notes"] = s.notes;
  return j;
}

std::string ParetoReportMarkdown(const ParetoSummary& s, const TuningSpec& spec) {
  std::ostringstream os;
  const std::size_t nobj = s.objective_names.size();
  auto objectives = [&](const Vector& v) {
    std::string text;
    for (std::size_t k = 0; k < nobj && k < v.size(); ++k)
      text += (k ? ", " : "") + s.objective_names[k] + " " + Fmt(v[k], "%.6g");
    return text;
  };
  os << "# petune pareto\n\n"
     << "- status: **" << ParetoStatusName(s.status) << "** (" << s.algorithm << ", seed " << s.seed
     << ")\n"
     << "- evaluations: " << s.evaluations << " (" << s.replayed << " replayed), "
     << Fmt(s.wall_time, "%.1f") << " s\n"
     << "- objectives: ";
  for (std::size_t k = 0; k < nobj; ++k)
    os << (k ? ", " : "") << "`" << s.objective_names[k] << "`";
  os << " (minimised)\n";
  if (!spec.objective.constraints.empty()) {
    os << "- constraints:";
    for (const Constraint& c : spec.objective.constraints) os << " `" << c.text << "`";
    os << "\n";
  }
  os << "- starting design: " << objectives(s.baseline_objectives) << " ("
     << objectives::EvaluationStatusName(s.baseline.status) << ")\n"
     << "- hypervolume: **"
     << Fmt(s.hypervolume.empty() ? 0.0 : s.hypervolume.back().hypervolume, "%.6g")
     << "** at the reference (" << objectives(s.reference) << "; " << s.reference_rule << ")";
  if (!s.default_reference.empty() && s.default_reference != s.reference)
    os << "; "
       << Fmt(s.hypervolume.empty() ? 0.0 : s.hypervolume.back().hypervolume_default_rule, "%.6g")
       << " at the default rule's (" << objectives(s.default_reference) << ")";
  os << "\n";
  if (!s.scope.empty())
    os << "- scope: designs beyond (" << objectives(s.scope)
       << ") are out of scope: " << s.out_of_scope << " evaluations, " << s.pruned
       << " of them pruned (" << Fmt(s.pruned_simulated_time_saved, "%.0f")
       << " s of simulated time, about " << Fmt(s.pruned_wall_time_saved, "%.1f")
       << " s of computing saved)\n";
  if (s.stages.size() > 1) {
    os << "- stages (evaluations): " << StagesText(s.stages) << "\n";
  }
  if (s.lag > 0) os << "- evaluation: " << EvaluationText(s.lag) << "\n";
  std::size_t dominating = 0;
  for (const ParetoPoint& p : s.front)
    if (Dominates(p.objectives, s.baseline_objectives)) ++dominating;
  os << "- front: " << s.front.size() << " designs, " << dominating
     << " of them dominate the starting design\n";
  if (s.knee >= 0)
    os << "- knee: #" << s.front[static_cast<std::size_t>(s.knee)].id << ", "
       << objectives(s.front[static_cast<std::size_t>(s.knee)].objectives) << "\n";
  for (const std::string& note : s.notes) os << "- note: " << note << "\n";
  os << "\n## Front\n\n| id |";
  for (const std::string& n : s.objective_names) os << " " << n << " |";
  os << "\n|---|";
  for (std::size_t k = 0; k < nobj; ++k) os << "---|";
  os << "\n";
  for (std::size_t i = 0; i < s.front.size(); ++i) {
    os << "| " << s.front[i].id << (static_cast<std::int64_t>(i) == s.knee ? " (knee)" : "")
       << " |";
    for (double v : s.front[i].objectives) os << " " << Fmt(v, "%.6g") << " |";
    os << "\n";
  }
  os << "\nEvery design is in front.json (parameters, metrics, certificate margins); "
        "`petune export DIR --pick ID` writes one as a problem file.\n";
  return os.str();
}

}  // namespace petune::tuning
