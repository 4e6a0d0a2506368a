// The page data of each kind of run directory, read from the files the run
// wrote. Values the page shows are the files' own (the front points'
// objectives and metrics from front.json, the tune's history from
// history.csv); only the trajectories come from simulating a design again.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "petune/core/channels.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"
#include "report_internal.hpp"

namespace petune::report::internal {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json Simulated(const json& problem, const ReportOptions& options, const std::string& what,
               PageData* page) {
  if (!options.simulate_designs) return json();
  ++page->designs_simulated;
  return SimulatedDesign(problem, options, what, &page->warnings);
}

json Value(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? json() : *it;
}

std::string Text(const json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_null()) return "";
  return value.dump();
}

// The provenance every page shows; `run` is the run's own record (front.json,
// summary.json, robustness.json).
json Provenance(const json& run, const fs::path& dir, const ReportOptions& options) {
  std::string command = options.command_line;
  if (command.empty()) command = Text(Value(run, "command_line"));
  json p = json::array();
  const auto add = [&](const std::string& key, const json& value) {
    p.push_back({{"key", key}, {"value", value.is_null() ? "-" : Text(value)}});
  };
  add("command line", command.empty() ? json("(not recorded)") : json(command));
  add("directory", dir.string());
  add("petune version (run)", Value(run, "petune_version"));
  add("petune version (report)", options.version);
  add("seed", Value(run, "seed"));
  add("spec hash", Value(run, "spec_hash"));
  if (const json wall = Value(run, "wall_time"); wall.is_number()) {
    std::ostringstream os;
    os.precision(4);
    os << wall.get<double>() << " s";
    add("wall time", os.str());
  } else {
    add("wall time", nullptr);
  }
  return p;
}

// Warnings about the designs' certificates.
void CertificateWarning(const json& metrics, const std::string& what,
                        std::vector<std::string>* warnings) {
  const json certified = Value(metrics, "certified");
  if (certified.is_number() && certified.get<double>() < 0.5)
    warnings->push_back(what +
                        " is not certified: the paper's bounds on T and Ts do not hold for it "
                        "(margin_T " +
                        Text(Value(metrics, "margin_T")) + ", margin_Ts " +
                        Text(Value(metrics, "margin_Ts")) + ")");
}

// The leading metric name of a constraint ("convergence_time <= baseline").
std::string ConstraintMetric(const std::string& text) {
  std::size_t end = 0;
  while (end < text.size() && (std::isalnum(static_cast<unsigned char>(text[end])) ||
                               text[end] == '_' || text[end] == '.'))
    ++end;
  return text.substr(0, end);
}

json Constraints(const json& spec_constraints) {
  json out = json::array();
  if (!spec_constraints.is_array()) return out;
  for (const json& c : spec_constraints) {
    const std::string text = c.is_string() ? c.get<std::string>() : Text(Value(c, "text"));
    if (text.empty()) continue;
    out.push_back(
        {{"text", text}, {"metric", ConstraintMetric(text)}, {"limit", Value(c, "limit")}});
  }
  return out;
}

// Objectives as {name: value} (front.json writes the baseline's and the
// initial designs' as arrays in the objectives' order, the points' by name).
json ObjectivesByName(const json& objectives, const std::vector<std::string>& names) {
  if (!objectives.is_array()) return objectives;
  json out = json::object();
  for (std::size_t k = 0; k < names.size() && k < objectives.size(); ++k)
    out[names[k]] = objectives[k];
  return out;
}

std::string ExportCommand(const std::string& dir, const json& id) {
  return "petune export " + ShellWord(dir) + " --pick " + id.dump();
}

std::string DirectoryName(const fs::path& dir, const ReportOptions& options) {
  return options.directory_name.empty() ? dir.string() : options.directory_name;
}

}  // namespace

PageData ParetoData(const fs::path& dir, const ReportOptions& options) {
  PageData page;
  const json front = io::ReadJsonFile((dir / "front.json").string());
  const std::string name = DirectoryName(dir, options);
  json& d = page.data;
  d["kind"] = "pareto";
  d["title"] = "petune pareto: " + name;
  d["provenance"] = Provenance(front, dir, options);
  d["provenance"].push_back({{"key", "algorithm"}, {"value", Text(Value(front, "algorithm"))}});
  d["provenance"].push_back({{"key", "evaluations"}, {"value", Text(Value(front, "evaluations"))}});
  std::vector<std::string>& warnings = page.warnings;

  const std::vector<std::string> objectives =
      front.at("objectives").get<std::vector<std::string>>();
  json p = {{"objectives", objectives},
            {"reference", Value(front, "reference")},
            {"reference_rule", Value(front, "reference_rule")},
            {"knee", Value(front, "knee")},
            {"knee_rule", Value(front, "knee_rule")},
            {"evaluations", Value(front, "evaluations")},
            {"stages", Value(front, "stages").is_array() ? front["stages"] : json::array()},
            {"hypervolume", json::array()},
            {"points", json::array()},
            {"initial", json::array()}};
  const json spec = Value(front, "spec");
  p["constraints"] = Constraints(Value(Value(spec, "objective"), "constraints"));

  const json baseline = Value(front, "baseline");
  const json start_problem = Value(front, "problem");
  const bool paper =
      start_problem.is_object() && start_problem == io::ProblemToJson(PaperExampleProblem());
  p["start"] = {{"label", paper ? "the paper's design (start)" : "starting design"},
                {"objectives", ObjectivesByName(Value(baseline, "objectives"), objectives)},
                {"metrics", Value(baseline, "metrics")},
                {"counts", FollowerCounts(Value(baseline, "metrics"), options.max_followers)}};
  if (const json initial = Value(front, "initial_designs"); initial.is_array())
    for (const json& i : initial)
      if (Value(i, "status") == "ok")
        p["initial"].push_back(
            {{"label", Text(Value(i, "label"))},
             {"objectives", ObjectivesByName(Value(i, "objectives"), objectives)}});

  for (const json& point : front.at("points")) {
    const json id = point.at("id");
    const std::string what = "front point #" + id.dump();
    json parameters = Value(point, "parameters");
    json constraint_values = json::object();
    for (const json& c : p["constraints"])
      constraint_values[c["metric"].get<std::string>()] =
          Value(Value(point, "metrics"), c["metric"].get<std::string>().c_str());
    json sim = Simulated(io::PointProblemJson(front, point), options, what, &page);
    const json recorded = Value(Value(point, "metrics"), "messages");
    if (sim.is_object() && recorded.is_number() &&
        sim["messages"].get<double>() != recorded.get<double>())
      warnings.push_back(what + " simulated again gives " + sim["messages"].dump() +
                         " messages; front.json records " + recorded.dump());
    CertificateWarning(Value(point, "metrics"), what, &warnings);
    p["points"].push_back(
        {{"id", id},
         {"objectives", ObjectivesByName(Value(point, "objectives"), objectives)},
         {"parameters", parameters.is_object() ? parameters : json::object()},
         {"constraints", constraint_values},
         {"margins", Value(point, "margins")},
         {"counts", FollowerCounts(Value(point, "metrics"), options.max_followers)},
         {"export", ExportCommand(name, id)},
         {"sim", std::move(sim)}});
  }

  // Every evaluation (evaluations.csv; a run of before it existed has none):
  // [x, y, feasible] of those that ended ok, and the count of each status.
  if (std::error_code ec; fs::is_regular_file(dir / "evaluations.csv", ec)) {
    const SimpleCsv evaluations = ReadSimpleCsv(dir / "evaluations.csv");
    if (evaluations.header.size() >= 3 + objectives.size() && objectives.size() >= 2) {
      json points = json::array(), statuses = json::object();
      for (const std::vector<std::string>& row : evaluations.rows) {
        statuses[row[1]] = statuses.value(row[1], 0) + 1;
        if (row[1] != "ok") continue;
        points.push_back(
            {Rounded(CsvNumber(row[3]), 6), Rounded(CsvNumber(row[4]), 6), row[2] == "1" ? 1 : 0});
      }
      p["evaluated"] = {{"count", evaluations.rows.size()}, {"statuses", statuses}, {"ok", points}};
    }
  }

  const SimpleCsv hv = ReadSimpleCsv(dir / "hypervolume.csv");
  const auto column = [&](const char* wanted) -> std::size_t {
    const auto it = std::find(hv.header.begin(), hv.header.end(), wanted);
    if (it == hv.header.end())
      throw InputError((dir / "hypervolume.csv").string(), std::string("no column ") + wanted);
    return static_cast<std::size_t>(it - hv.header.begin());
  };
  const std::size_t evaluations = column("evaluations"), volume = column("hypervolume");
  for (const std::vector<std::string>& row : hv.rows)
    p["hypervolume"].push_back({CsvNumber(row[evaluations]), Rounded(CsvNumber(row[volume]), 8)});

  // The run's own warnings.
  if (const json notes = Value(front, "notes"); notes.is_array())
    for (const json& n : notes) warnings.push_back(Text(n));
  if (Value(front, "status") != "front")
    warnings.push_back("no feasible design was found (status " + Text(Value(front, "status")) +
                       "): the front is empty; front.json lists the least infeasible");
  const json evals = Value(front, "evaluations");
  for (const json& stage : p["stages"])
    if (Value(stage, "name") == "tied" && evals.is_number() && Value(stage, "end").is_number() &&
        stage["end"].get<double>() >= evals.get<double>())
      warnings.push_back("the tied stage covers the whole budget (" + evals.dump() +
                         " evaluations): no evaluation had its per-follower parameters free");
  if (const json out = Value(front, "out_of_scope"); out.is_number() && out.get<double>() > 0) {
    std::ostringstream os;
    os << out.dump() << " of " << evals.dump()
       << " evaluations were out of the reference box (scope), " << Text(Value(front, "pruned"))
       << " of them pruned";
    warnings.push_back(os.str());
  }
  CertificateWarning(Value(baseline, "metrics"), "the starting design", &warnings);
  d["pareto"] = std::move(p);
  return page;
}

PageData TuneData(const fs::path& dir, const ReportOptions& options) {
  PageData page;
  const json summary = io::ReadJsonFile((dir / "summary.json").string());
  const json best_problem = io::ReadJsonFile((dir / "best.json").string());
  const std::string name = DirectoryName(dir, options);
  json& d = page.data;
  d["kind"] = "tune";
  d["title"] = "petune tune: " + name;
  d["provenance"] = Provenance(summary, dir, options);
  d["provenance"].push_back({{"key", "method"}, {"value", Text(Value(summary, "method"))}});
  d["provenance"].push_back(
      {{"key", "evaluations"}, {"value", Text(Value(summary, "evaluations"))}});
  d["provenance"].push_back({{"key", "status"}, {"value", Text(Value(summary, "status"))}});
  std::vector<std::string>& warnings = page.warnings;

  const SimpleCsv history = ReadSimpleCsv(dir / "history.csv");
  const std::size_t columns = history.header.size();
  if (columns < 3 || history.header[0] != "index" || history.header[1] != "status" ||
      history.header[2] != "objective")
    throw InputError((dir / "history.csv").string(),
                     "expected the header to begin 'index,status,objective'");
  // index, status, objective, g0..gK, parameters..., metrics..., wall_time, reason
  std::size_t first_parameter = 3;
  while (first_parameter < columns && history.header[first_parameter].size() > 1 &&
         history.header[first_parameter][0] == 'g' &&
         history.header[first_parameter].find_first_not_of("0123456789", 1) == std::string::npos)
    ++first_parameter;
  std::size_t first_metric = first_parameter;
  while (first_metric < columns && history.header[first_metric] != "wall_time" &&
         ParseMetricName(history.header[first_metric]).definition == nullptr)
    ++first_metric;

  json t = {{"objective", Text(Value(Value(summary, "objective"), "text"))},
            {"constraints", Constraints(Value(summary, "constraints"))},
            {"best_index", Value(summary, "best_index")},
            {"history", json::array()}};
  const auto parameters_of = [&](const std::vector<std::string>& row) {
    json out = json::object();
    for (std::size_t c = first_parameter; c < first_metric; ++c)
      out[history.header[c]] = CsvNumber(row[c]);
    return out;
  };
  json start_parameters = json::object(), best_parameters = json::object();
  const json best_index = Value(summary, "best_index");
  for (const std::vector<std::string>& row : history.rows) {
    const double index = CsvNumber(row[0]);
    bool feasible = row[1] == "ok";
    for (std::size_t c = 3; c < first_parameter; ++c) feasible = feasible && CsvNumber(row[c]) <= 0;
    t["history"].push_back({index, Rounded(CsvNumber(row[2]), 8), feasible ? 1 : 0, row[1]});
    if (index == 0) start_parameters = parameters_of(row);
    if (best_index.is_number() && index == best_index.get<double>())
      best_parameters = parameters_of(row);
  }
  const json start_metrics = Value(summary, "baseline_metrics");
  const json best_metrics = Value(summary, "best_metrics");
  t["start"] = {
      {"label", "starting design"},
      {"objective", Value(summary, "baseline_objective")},
      {"metrics", start_metrics},
      {"parameters", start_parameters},
      {"counts", FollowerCounts(start_metrics, options.max_followers)},
      {"sim", Simulated(Value(summary, "problem"), options, "the starting design", &page)}};
  t["best"] = {{"label", "tuned design (best.json)"},
               {"objective", Value(summary, "best_objective")},
               {"metrics", best_metrics},
               {"parameters", best_parameters},
               {"counts", FollowerCounts(best_metrics, options.max_followers)},
               {"export", "petune export " + ShellWord(name) + " -o best-export.json"},
               {"sim", Simulated(best_problem, options, "the tuned design", &page)}};
  if (Value(summary, "best_feasible") != true) {
    const json hint = Value(summary, "hint");  // what happened and what to try
    warnings.push_back("no feasible design was found: best.json is the least infeasible" +
                       (hint.is_string() ? "; " + hint.get<std::string>() : std::string()));
  }
  // The run's warnings about its best design (summary.json, as report.md
  // lists them) but the round-off ones, which this page's own simulation of
  // best.json adds.
  if (const json listed = Value(summary, "warnings"); listed.is_array())
    for (const json& w : listed)
      if (w.is_string() &&
          w.get<std::string>().find("below the round-off level") == std::string::npos)
        warnings.push_back("the tuned design: " + w.get<std::string>());
  CertificateWarning(best_metrics, "the tuned design", &warnings);
  CertificateWarning(start_metrics, "the starting design", &warnings);
  d["tune"] = std::move(t);
  return page;
}

PageData SimulateData(const fs::path& dir, const ReportOptions& options) {
  PageData page;
  const json summary = io::ReadJsonFile((dir / "summary.json").string());
  json& d = page.data;
  d["kind"] = "simulate";
  d["title"] = "petune simulate: " + DirectoryName(dir, options);
  d["provenance"] = Provenance(summary, dir, options);
  const json metrics = Value(summary, "metrics");
  const json end_time = Value(summary, "end_time");
  json s = {
      {"metrics", metrics},
      {"counts", json::object()},
      {"sim", RecordedDesign(dir, end_time.is_number() ? end_time.get<double>() : 1.0, options)}};
  // summary.json's events: {"petm_a": [per follower], ...}
  if (const json events = Value(summary, "events"); events.is_object())
    for (const ChannelInfo& info : Channels())
      if (const json c = Value(events, std::string(info.file_key).c_str()); c.is_array()) {
        json drawn = json::array();
        for (std::size_t i = 0; i < c.size() && i < static_cast<std::size_t>(options.max_followers);
             ++i)
          drawn.push_back(c[i]);
        s["counts"][std::string(info.name)] = std::move(drawn);
      }
  if (const json w = Value(summary, "warnings"); w.is_array())
    for (const json& item : w)
      page.warnings.push_back(Text(Value(item, "message")).empty() ? Text(item)
                                                                   : Text(Value(item, "message")));
  if (const json status = Value(summary, "status"); status.is_string() && status != "completed")
    page.warnings.push_back("the simulation did not complete: " + Text(status) + " " +
                            Text(Value(summary, "message")));
  if (const json conv = Value(metrics, "convergence_time"); metrics.is_object() && conv.is_null())
    page.warnings.push_back("the followers did not converge by the horizon");
  d["simulate"] = std::move(s);
  return page;
}

PageData RobustnessData(const fs::path& dir, const ReportOptions& options) {
  PageData page;
  const json study = io::ReadJsonFile((dir / "robustness.json").string());
  json& d = page.data;
  d["kind"] = "robustness";
  d["title"] = "petune robustness: " + DirectoryName(dir, options);
  d["provenance"] = Provenance(study, dir, options);
  d["provenance"].push_back({{"key", "design"}, {"value", Text(Value(study, "design"))}});
  d["provenance"].push_back({{"key", "source"}, {"value", Text(Value(study, "source"))}});
  d["provenance"].push_back(
      {{"key", "scenario seed"}, {"value", Text(Value(study, "scenario_seed"))}});
  const SimpleCsv scenarios = ReadSimpleCsv(dir / "scenarios.csv");
  json r = {{"header", scenarios.header}, {"rows", json::array()}, {"study", study}};
  for (const std::vector<std::string>& row : scenarios.rows) {
    json values = json::array();
    for (const std::string& field : row) {
      const double v = CsvNumber(field);
      values.push_back(std::isnan(v) && field != "nan" ? json(field) : Rounded(v, 8));
    }
    r["rows"].push_back(std::move(values));
  }
  if (const json failures = Value(study, "not_ok"); failures.is_array() && !failures.empty())
    page.warnings.push_back(std::to_string(failures.size()) + " of " +
                            std::to_string(scenarios.rows.size()) +
                            " scenarios did not end ok (listed under Failing scenarios)");
  if (const json certified = Value(study, "certified"); certified.is_number()) {
    std::ostringstream os;
    os << certified.dump() << " of " << scenarios.rows.size()
       << " scenarios certified (the paper's bounds hold for the scenario's own plant)";
    if (certified.get<double>() < static_cast<double>(scenarios.rows.size()))
      page.warnings.push_back(os.str());
  }
  d["robustness"] = std::move(r);
  return page;
}

}  // namespace petune::report::internal
