// The extension module petune._petune (pybind11); python/petune/__init__.py
// is the public face (docs/library.md). Problems cross the boundary as JSON
// text (the problem file format), results as objects with numpy arrays or as
// the dictionaries of the CLI's JSON outputs. The GIL is released while C++
// simulates or searches; callbacks take it back.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "petune/codegen/c_export.hpp"
#include "petune/core/channels.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/design/design.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"
#include "petune/objectives/certificate.hpp"
#include "petune/objectives/robustness.hpp"
#include "petune/objectives/scenario_spec.hpp"
#include "petune/objectives/units.hpp"
#include "petune/theory/theory.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/spec.hpp"
#include "petune/tuning/tuner.hpp"

namespace py = pybind11;
using nlohmann::json;

namespace petune::python {
namespace {

constexpr const char* kVersion = PETUNE_VERSION;

py::object ToPython(const json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// JSON has no inf / NaN: non-finite numbers become null.
json Number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

py::array_t<double> Array(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}
py::array_t<double> Array(const Eigen::MatrixXd& m) {
  py::array_t<double> out({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto a = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index k = 0; k < m.cols(); ++k) a(i, k) = m(i, k);
  return out;
}
py::array_t<double> Array(const Eigen::VectorXd& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

// A simulation and its problem (for ResultToJson).
struct Simulation {
  Problem problem;
  SimulationResult result;
};

Simulation Simulate(const Problem& problem, bool trajectories) {
  RunOptions options;
  options.record_trajectories = trajectories;
  py::gil_scoped_release release;
  return {problem, petune::Simulate(problem, options)};
}

// The certificate as `petune check --json` prints it (one writer for both).
json CertifyJson(const Problem& problem, const std::string& reading, const std::string& file) {
  const theory::PhiReading phi = objectives::ParsePhiReading(reading, "phi_reading");
  theory::CertificationReport report;
  {
    py::gil_scoped_release release;
    report = theory::Certify(problem, phi);
  }
  return objectives::CertificateToJson(problem, report, file);
}

// A Python progress callback called from C++ threads: the GIL is taken for
// the call; a Python exception stops the run and is raised afterwards.
class Callback {
 public:
  explicit Callback(py::object function) : function_(std::move(function)) {}
  void Call(const json& progress) {
    if (function_.is_none()) return;
    py::gil_scoped_acquire acquire;
    if (error_) return;
    try {
      function_(ToPython(progress));
    } catch (py::error_already_set& e) {
      error_ = std::make_unique<py::error_already_set>(std::move(e));
      failed_ = true;
    }
  }
  bool failed() const { return failed_.load(); }  // polled without the GIL
  void RaiseIfFailed() {
    if (error_) throw std::move(*error_);
  }
  ~Callback() {
    if (error_) {
      py::gil_scoped_acquire acquire;
      error_.reset();
    }
  }

 private:
  py::object function_;
  std::unique_ptr<py::error_already_set> error_;  // under the GIL
  std::atomic<bool> failed_{false};
};

struct TuneResult {
  json summary;  // summary.json of `petune tune`
  json best;     // best.json: the tuned problem file
  std::string report;
};

TuneResult Tune(const Problem& problem, const std::string& spec_text, int threads,
                const std::string& journal, bool resume, std::optional<std::uint64_t> seed,
                std::optional<std::int64_t> budget, py::object progress) {
  const tuning::TuningSpec spec = tuning::ParseTuningSpec(json::parse(spec_text), problem);
  tuning::TuneOptions options;
  options.threads = threads;
  options.journal_path = journal;
  options.resume = resume;
  options.seed = seed;
  options.budget = budget;
  Callback callback(std::move(progress));
  options.stop = [&] { return callback.failed(); };
  options.on_progress = [&](const tuning::Progress& p) {
    callback.Call({{"done", p.done},
                   {"budget", p.budget},
                   {"replayed", p.replayed},
                   {"best_objective", p.has_best ? Number(p.best_objective) : json(nullptr)},
                   {"best_feasible", p.best_feasible},
                   {"elapsed", p.elapsed},
                   {"eta", p.eta}});
  };
  TuneResult out;
  {
    py::gil_scoped_release release;
    const tuning::TuneSummary s = tuning::Tune(problem, spec, options);
    out.summary = tuning::TuneSummaryJson(s, spec);
    out.summary["petune_version"] = kVersion;
    out.best = tuning::BestProblemJson(s);
    out.report = tuning::ReportMarkdown(s, spec);
  }
  callback.RaiseIfFailed();
  return out;
}

struct ParetoResult {
  json front;    // front.json of `petune pareto`
  json summary;  // summary.json
  std::string report;
};

ParetoResult Pareto(const Problem& problem, const std::string& spec_text, int threads,
                    const std::string& journal, bool resume, std::optional<std::uint64_t> seed,
                    std::optional<std::int64_t> budget, std::vector<double> reference, bool prune,
                    py::object progress) {
  const tuning::TuningSpec spec = tuning::ParseTuningSpec(json::parse(spec_text), problem);
  tuning::ParetoOptions options;
  options.threads = threads;
  options.journal_path = journal;
  options.resume = resume;
  options.seed = seed;
  options.budget = budget;
  options.reference = std::move(reference);
  options.prune = prune;
  Callback callback(std::move(progress));
  options.stop = [&] { return callback.failed(); };
  options.on_generation = [&](const tuning::ParetoProgress& p) {
    callback.Call({{"generation", p.generation},
                   {"done", p.done},
                   {"budget", p.budget},
                   {"replayed", p.replayed},
                   {"front_size", p.front_size},
                   {"hypervolume", Number(p.hypervolume)},
                   {"elapsed", p.elapsed},
                   {"eta", p.eta}});
  };
  ParetoResult out;
  {
    py::gil_scoped_release release;
    const tuning::ParetoSummary s = tuning::RunPareto(problem, spec, options);
    out.front = tuning::FrontJson(s, spec);
    out.summary = tuning::ParetoSummaryJson(s);
    out.summary["petune_version"] = kVersion;
    out.report = tuning::ParetoReportMarkdown(s, spec);
  }
  callback.RaiseIfFailed();
  return out;
}

// `petune robustness`: the design (a problem file's JSON, as the export
// sources give it) studied over the scenario section of `scenarios_text` (a
// tuning spec or the section alone); robustness.json with the design's
// description, its source and the scenario seed, as the CLI writes it.
json RobustnessJson(const std::string& problem_text, const std::string& what, const json& source,
                    const std::string& scenarios_text, std::optional<long long> count,
                    std::optional<long long> seed, int threads, py::object progress) {
  const Problem design = io::ParseProblem(json::parse(problem_text));
  objectives::ScenarioFileOptions file;
  file.count = count;
  file.seed = seed;
  file.file_path = "scenarios";
  file.count_path = "count";
  file.seed_path = "seed";
  const objectives::ScenarioOptions scenarios =
      objectives::ReadScenarioFile(json::parse(scenarios_text), design, file);
  Callback callback(std::move(progress));
  // Stops the study when the callback raised (its exception is raised below).
  std::atomic<bool> cancel{false};
  objectives::RobustnessOptions options;
  options.threads = threads;
  options.cancel = &cancel;
  options.progress = [&](std::int64_t done, std::int64_t total) {
    callback.Call({{"done", done}, {"total", total}});
    if (callback.failed()) cancel = true;
  };
  json out;
  try {
    py::gil_scoped_release release;
    out = objectives::RobustnessToJson(objectives::StudyRobustness(design, scenarios, options));
  } catch (const Cancelled&) {
    callback.RaiseIfFailed();
    throw;
  }
  callback.RaiseIfFailed();
  out["design"] = what;
  out["source"] = source;
  out["scenario_seed"] = scenarios.seed;
  return out;
}

// `petune design --json`: a problem file's JSON that may leave out K and L
// (the design sets them) and a design spec.
json DesignJson(const std::string& problem_text, const std::string& spec_text) {
  io::ParseOptions parse;
  parse.allow_missing_gains = true;
  const Problem problem = io::ParseProblem(json::parse(problem_text), parse);
  const design::DesignOptions options =
      spec_text.empty() ? design::DesignOptions{} : design::ParseDesignSpec(json::parse(spec_text));
  design::DesignSummary s;
  {
    py::gil_scoped_release release;
    s = design::DesignFromTheory(problem, options);
  }
  return design::DesignToJson(s);
}

// Translates petune's typed errors; InputError carries the field path.
void TranslateErrors(std::exception_ptr error) {
  try {
    if (error) std::rethrow_exception(error);
  } catch (const InputError& e) {
    const py::object type = py::module_::import("petune._petune").attr("InputError");
    py::object instance = type(e.what());
    instance.attr("path") = e.path();
    PyErr_SetObject(type.ptr(), instance.ptr());
  } catch (const NumericalError& e) {
    PyErr_SetString(py::module_::import("petune._petune").attr("NumericalError").ptr(), e.what());
  } catch (const Error& e) {
    PyErr_SetString(py::module_::import("petune._petune").attr("Error").ptr(), e.what());
  } catch (const json::exception& e) {
    // JSON text from Python that nlohmann rejects (e.g. NaN as a number).
    PyErr_SetString(PyExc_ValueError, e.what());
  }
}

}  // namespace
}  // namespace petune::python

PYBIND11_MODULE(_petune, m) {
  using namespace petune;
  using namespace petune::python;
  m.doc() = "petune's C++ core; use the package petune (docs/library.md).";
  m.attr("__version__") = kVersion;
  // The channels' names in the channel table's order (core/channels.hpp):
  // Simulation.counts and event_times are keyed by them.
  py::tuple channels(kChannelCount);
  for (int k = 0; k < kChannelCount; ++k)
    channels[k] = std::string(Channels()[static_cast<std::size_t>(k)].name);
  m.attr("CHANNELS") = channels;

  // petune.Error (a RuntimeError); InputError is both a petune.Error and a
  // ValueError, with the attribute `path` (the field, "" when none).
  const py::object error = py::reinterpret_steal<py::object>(
      PyErr_NewException("petune.Error", PyExc_RuntimeError, nullptr));
  const py::tuple input_bases = py::make_tuple(error, py::handle(PyExc_ValueError));
  const py::object input_error = py::reinterpret_steal<py::object>(
      PyErr_NewException("petune.InputError", input_bases.ptr(), nullptr));
  input_error.attr("path") = "";
  m.attr("Error") = error;
  m.attr("InputError") = input_error;
  m.attr("NumericalError") = py::reinterpret_steal<py::object>(
      PyErr_NewException("petune.NumericalError", error.ptr(), nullptr));
  py::register_exception_translator(&TranslateErrors);

  py::class_<Problem>(m, "Problem")
      .def_property_readonly("followers",
                             [](const Problem& p) { return p.system.followers.size(); })
      .def("to_json", [](const Problem& p) { return io::ProblemToJson(p).dump(); });

  m.def("parse_problem",
        [](const std::string& text) { return io::ParseProblem(json::parse(text)); });
  m.def("load_problem", &io::LoadProblemFile, py::arg("path"));
  m.def("paper_example", &PaperExampleProblem);
  m.def("apply_overrides", [](const Problem& p, const std::vector<std::string>& assignments) {
    json document = io::ProblemToJson(p);
    for (const std::string& a : assignments) io::ApplyOverride(document, a);
    return io::ParseProblem(document);
  });
  m.def("unit_of", [](const std::string& name) { return objectives::UnitOf(name); });
  m.def(
      "certify",
      [](const Problem& p, const std::string& reading, const std::string& file) {
        return ToPython(CertifyJson(p, reading, file));
      },
      py::arg("problem"), py::arg("phi_reading"), py::arg("file"));

  py::class_<Simulation>(m, "Simulation")
      .def_property_readonly(
          "status",
          [](const Simulation& s) { return std::string(SimulationStatusName(s.result.status)); })
      .def_property_readonly("messages", [](const Simulation& s) { return s.result.messages; })
      .def_property_readonly("convergence_time",
                             [](const Simulation& s) { return s.result.convergence_time; })
      .def_property_readonly("final_error",
                             [](const Simulation& s) { return s.result.final_error; })
      .def_property_readonly("max_error", [](const Simulation& s) { return s.result.max_error; })
      .def_property_readonly("iae", [](const Simulation& s) { return s.result.iae; })
      .def_property_readonly("ise", [](const Simulation& s) { return s.result.ise; })
      .def_property_readonly("control_effort",
                             [](const Simulation& s) { return s.result.control_effort; })
      .def("counts",
           [](const Simulation& s, int channel) {
             return s.result.events.at(static_cast<std::size_t>(channel)).counts;
           })
      .def("event_times",
           [](const Simulation& s, int channel) {
             py::list out;
             for (const std::vector<double>& t :
                  s.result.events.at(static_cast<std::size_t>(channel)).times)
               out.append(Array(t));
             return out;
           })
      .def_property_readonly("has_trajectories",
                             [](const Simulation& s) { return s.result.has_trajectories; })
      .def("trajectories",
           [](const Simulation& s) {
             const Trajectories& tr = s.result.trajectories;
             py::dict out;
             out["t"] = Array(tr.t);
             out["v"] = Array(tr.v);
             const auto per_follower = [](const auto& list) {
               py::list l;
               for (const auto& x : list) l.append(Array(x));
               return l;
             };
             out["r"] = per_follower(tr.r);
             out["y"] = per_follower(tr.y);
             out["e"] = per_follower(tr.e);
             out["u"] = per_follower(tr.u);
             out["e_norm"] = per_follower(tr.e_norm);
             return out;
           })
      .def("to_dict",
           [](const Simulation& s) { return ToPython(io::ResultToJson(s.problem, s.result)); })
      .def_property_readonly("problem", [](const Simulation& s) { return s.problem; });
  m.def("simulate", &petune::python::Simulate, py::arg("problem"), py::arg("trajectories") = true);

  py::class_<TuneResult>(m, "TuneResult")
      .def_property_readonly("summary", [](const TuneResult& r) { return ToPython(r.summary); })
      .def_property_readonly("best_problem_json", [](const TuneResult& r) { return r.best.dump(); })
      .def_property_readonly("report", [](const TuneResult& r) { return r.report; });
  m.def("tune", &petune::python::Tune, py::arg("problem"), py::arg("spec"), py::arg("threads"),
        py::arg("journal"), py::arg("resume"), py::arg("seed"), py::arg("budget"),
        py::arg("progress"));

  py::class_<ParetoResult>(m, "ParetoResult")
      .def_property_readonly("front", [](const ParetoResult& r) { return ToPython(r.front); })
      .def_property_readonly("front_json", [](const ParetoResult& r) { return r.front.dump(); })
      .def_property_readonly("summary", [](const ParetoResult& r) { return ToPython(r.summary); })
      .def_property_readonly("report", [](const ParetoResult& r) { return r.report; });
  m.def("pareto", &petune::python::Pareto, py::arg("problem"), py::arg("spec"), py::arg("threads"),
        py::arg("journal"), py::arg("resume"), py::arg("seed"), py::arg("budget"),
        py::arg("reference"), py::arg("prune"), py::arg("progress"));

  m.def(
      "robustness",
      [](const std::string& problem_text, const std::string& what, py::object source,
         const std::string& scenarios_text, std::optional<long long> count,
         std::optional<long long> seed, int threads, py::object progress) {
        const json source_json =
            source.is_none() ? json(nullptr) : json(py::cast<std::string>(source));
        return ToPython(RobustnessJson(problem_text, what, source_json, scenarios_text, count, seed,
                                       threads, std::move(progress)));
      },
      py::arg("problem"), py::arg("what"), py::arg("source"), py::arg("scenarios"),
      py::arg("count"), py::arg("seed"), py::arg("threads"), py::arg("progress"));
  m.def(
      "design",
      [](const std::string& problem_text, const std::string& spec_text) {
        return ToPython(DesignJson(problem_text, spec_text));
      },
      py::arg("problem"), py::arg("spec"));

  m.def("pick_front_point", [](const std::string& front_text, const std::string& pick) {
    const json front = json::parse(front_text);
    const json& point = io::PickFrontPoint(front, pick);
    return py::make_tuple(io::PointProblemJson(front, point).dump(),
                          io::PointProvenance(front, point, kVersion).dump());
  });
  m.def("load_export_source", [](const std::string& path, std::optional<std::string> pick) {
    const io::ExportSource s = io::LoadExportSource(path, pick, kVersion);
    return py::make_tuple(s.problem.dump(), s.provenance.dump(), s.what);
  });
  m.def("export_text",
        [](const std::string& problem_text, const std::string& provenance_text,
           const std::string& format) -> py::object {
          const json problem = json::parse(problem_text);
          const json provenance = json::parse(provenance_text);
          if (format == "json") return py::str(io::ReadableJson(problem));
          if (format == "c-header")
            return py::str(codegen::DesignCHeader(io::ParseProblem(problem), provenance));
          if (format == "c") {
            const codegen::ControllerSources c =
                codegen::ControllerC(io::ParseProblem(problem), provenance);
            py::dict files;
            files["petune_controller.h"] = c.header;
            files["petune_controller.c"] = c.source;
            files["petune_example.c"] = c.example;
            return files;
          }
          throw InputError("format",
                           "must be \"json\", \"c-header\" or \"c\", not \"" + format + "\"");
        });
}
