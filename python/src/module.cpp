// The extension module petune._petune (pybind11); python/petune/__init__.py
// is the public face (docs/library.md). Problems cross the boundary as JSON
// text (the problem file format), results as objects with numpy arrays or as
// the dictionaries of the CLI's JSON outputs. The GIL is released while C++
// simulates or searches; callbacks take it back. Called from Python's main
// thread, the long calls run their C++ work on a second thread while the
// caller looks at Python's signals (Ctrl-C) and runs the progress callbacks
// (Watch).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "petune/codegen/c_export.hpp"
#include "petune/core/channels.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/core/thread_pool.hpp"
#include "petune/design/design.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"
#include "petune/objectives/certificate.hpp"
#include "petune/objectives/robustness.hpp"
#include "petune/objectives/scenario_spec.hpp"
#include "petune/objectives/units.hpp"
#include "petune/search/internal/run_lock.hpp"
#include "petune/theory/theory.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/space.hpp"
#include "petune/tuning/spec.hpp"
#include "petune/tuning/tuner.hpp"

namespace py = pybind11;
using nlohmann::json;

namespace petune::python {
namespace {

constexpr const char* kVersion = PETUNE_VERSION;

py::object ToPython(const json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// "nan", "inf" or "-inf" (as Python prints them).
std::string NonFinite(double x) { return std::isnan(x) ? "nan" : x > 0 ? "inf" : "-inf"; }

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

// A long C++ call made from Python: Ctrl-C and the progress callback.
//
// Python runs signal handlers only in its main thread, and only when that
// thread looks (PyErr_CheckSignals); a C++ call that holds it for minutes
// would never see Ctrl-C. So, called from the main thread, Run() puts the
// work on a second thread and the caller waits with the GIL released,
// waking every kSignalPoll to run the signal handlers. When one raises
// (KeyboardInterrupt, or whatever a handler of the user's raises), the run
// is cancelled (cancel(): the simulations in flight stop within a fraction
// of a second, a tune or pareto run stops as the CLI's does on Ctrl-C,
// its journal holding every evaluation it recorded) and, once the work has
// ended, that exception is raised. The progress callback runs in the
// caller's thread too, where it ran before: the work's threads hand it
// over and wait; an exception raised in it stops the run (stopped()) and is
// raised afterwards. From any other thread (no signals to see there) the
// work runs in place with the GIL released and the callback takes it back.
class Watch {
 public:
  static constexpr std::chrono::milliseconds kSignalPoll{50};

  explicit Watch(py::object progress = py::none()) : progress_(std::move(progress)) {}
  Watch(const Watch&) = delete;
  Watch& operator=(const Watch&) = delete;
  ~Watch() {
    if (error_) {  // normally raised by Run; an exception_ptr may hold a Python object
      py::gil_scoped_acquire acquire;
      error_ = nullptr;
    }
  }

  // For RunOptions / TuneOptions / ParetoOptions / RobustnessOptions::cancel.
  const std::atomic<bool>* cancel() const { return &cancel_; }
  void Cancel() { cancel_ = true; }
  // A callback or a signal handler raised: the run should stop.
  bool stopped() const { return stopped_.load(); }

  // From the work's threads: progress(dict) in the caller's thread.
  void Progress(const json& progress) {
    if (progress_.is_none() || stopped()) return;
    Call([&] { progress_(ToPython(progress)); });
  }

  // Runs work() (GIL released) and returns its result; raises the first
  // exception of a callback or a signal handler, else the work's own.
  template <class F>
  auto Run(F work) -> decltype(work()) {
    using R = decltype(work());
    std::optional<R> out;
    std::exception_ptr work_error;
    if (!InMainThread()) {
      py::gil_scoped_release release;
      try {
        out.emplace(work());
      } catch (...) {
        work_error = std::current_exception();
      }
    } else {
      py::gil_scoped_release release;
      handing_over_ = true;
      std::thread worker([&] {
        try {
          out.emplace(work());
        } catch (...) {
          work_error = std::current_exception();
        }
        const std::lock_guard<std::mutex> lock(mutex_);
        done_ = true;
        changed_.notify_all();
      });
      Serve();
      worker.join();
      handing_over_ = false;
    }
    RaiseIfFailed();
    if (work_error) std::rethrow_exception(work_error);
    return std::move(*out);
  }

 private:
  static bool InMainThread() {
    const py::module_ threading = py::module_::import("threading");
    return threading.attr("current_thread")().is(threading.attr("main_thread")());
  }

  // Under the GIL: the first error is kept, the run stops.
  void Fail(std::exception_ptr error, bool cancel) {
    if (!error_) error_ = std::move(error);
    stopped_ = true;
    if (cancel) cancel_ = true;
  }
  void RaiseIfFailed() {
    if (!error_) return;
    std::exception_ptr error = std::move(error_);
    error_ = nullptr;
    std::rethrow_exception(error);
  }

  // f() under the GIL in the caller's thread; a Python exception stops the run.
  void Call(const std::function<void()>& f) {
    const auto guarded = [&] {
      if (stopped()) return;
      try {
        f();
      } catch (...) {
        Fail(std::current_exception(), false);
      }
    };
    if (!handing_over_) {
      py::gil_scoped_acquire acquire;
      guarded();
      return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return task_ == nullptr; });  // one at a time
    const std::function<void()> task = guarded;
    task_ = &task;
    const std::uint64_t ticket = ++posted_;
    changed_.notify_all();
    changed_.wait(lock, [&] { return served_ >= ticket; });
  }

  // The caller's loop (GIL released) until the work is done: the handed-over
  // callbacks and, every kSignalPoll, Python's signal handlers.
  void Serve() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!done_) {
      changed_.wait_for(lock, kSignalPoll, [&] { return done_ || task_ != nullptr; });
      if (done_) break;  // a signal now is the interpreter's, as after any call
      const std::function<void()>* task = task_;
      lock.unlock();
      {
        py::gil_scoped_acquire acquire;
        if (task) (*task)();
        if (!error_ && PyErr_CheckSignals() != 0) {
          try {
            throw py::error_already_set();
          } catch (...) {
            Fail(std::current_exception(), true);
          }
        }
      }
      lock.lock();
      if (task) {
        task_ = nullptr;
        ++served_;
        changed_.notify_all();
      }
    }
  }

  py::object progress_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> stopped_{false};
  std::exception_ptr error_;  // under the GIL
  std::atomic<bool> handing_over_{false};
  std::mutex mutex_;
  std::condition_variable changed_;
  bool done_ = false;                            // under mutex_
  const std::function<void()>* task_ = nullptr;  // under mutex_
  std::uint64_t posted_ = 0, served_ = 0;        // under mutex_
};

// A simulation and its problem (for ResultToJson), with the design's
// certificate as `petune simulate` checks it (a warning, not a failure).
struct Simulation {
  Problem problem;
  SimulationResult result;
  bool checked = false;  // certify was asked for
  bool certified = false;
  std::string certificate;  // CertificationReport::BriefReport(), or why it could not be checked
  std::vector<std::string> design_warnings;  // CertificationReport::warnings
};

Simulation Simulate(const Problem& problem, bool trajectories, bool certify) {
  Watch watch;
  RunOptions options;
  options.record_trajectories = trajectories;
  options.cancel = watch.cancel();  // Ctrl-C stops the integration loop
  return watch.Run([&] {
    Simulation out;
    out.problem = problem;
    out.result = petune::Simulate(problem, options);
    if (certify && out.result.status != SimulationStatus::kCancelled) {
      out.checked = true;
      try {
        const theory::CertificationReport report = theory::Certify(problem);
        out.certified = report.certified;
        out.certificate = report.BriefReport();
        out.design_warnings = report.warnings;
      } catch (const Error& e) {  // the theory does not apply: not certified
        out.certificate = e.what();
      }
    }
    return out;
  });
}

// One evaluation of a tune or pareto run, as history.csv holds it.
struct HistoryRow {
  std::int64_t index = 0;
  std::string status, reason;
  tuning::Vector fitness;      // objectives, then constraints g_k
  std::vector<double> params;  // the free parameters in their units
  objectives::MetricValues metrics;
  bool feasible = false;
  double wall_time = 0.0;
};

struct History {
  std::vector<std::string> names;       // the free parameters
  std::vector<std::string> objectives;  // the objectives' names (fitness' first entries)
  std::size_t constraints = 0;
  std::vector<HistoryRow> rows;
};

History MakeHistory(const std::vector<tuning::EvaluationRecord>& records,
                    const tuning::ParameterSpace& space, std::vector<std::string> objective_names,
                    std::size_t constraints, double tolerance) {
  History h;
  h.names = space.names();
  h.objectives = std::move(objective_names);
  h.constraints = constraints;
  for (const tuning::EvaluationRecord& r : records) {
    HistoryRow row;
    row.index = r.index;
    row.status = objectives::EvaluationStatusName(r.detail.evaluation.status);
    row.reason = r.detail.evaluation.reason;
    row.fitness = r.detail.fitness;
    row.params = space.External(r.x);
    row.metrics = r.detail.evaluation.metrics;
    row.feasible = tuning::Feasible(r.detail, h.objectives.size(), tolerance);
    row.wall_time = r.wall_time;
    h.rows.push_back(std::move(row));
  }
  return h;
}

py::dict Params(const std::vector<std::string>& names, const std::vector<double>& values) {
  py::dict out;
  for (std::size_t k = 0; k < names.size() && k < values.size(); ++k)
    out[py::str(names[k])] = values[k];
  return out;
}

// [{"index", "status", "feasible", "objective" | "objectives", "constraints",
//   "params", "metrics", "wall_time", "reason"}, ...] (NaN stays NaN).
py::list HistoryList(const History& h, bool single) {
  py::list out;
  for (const HistoryRow& row : h.rows) {
    py::dict d;
    d["index"] = row.index;
    d["status"] = row.status;
    d["feasible"] = row.feasible;
    const std::size_t nobj = h.objectives.size();
    if (single) {
      d["objective"] = row.fitness.empty() ? std::nan("") : row.fitness[0];
    } else {
      py::dict objectives;
      for (std::size_t k = 0; k < nobj; ++k)
        objectives[py::str(h.objectives[k])] =
            k < row.fitness.size() ? row.fitness[k] : std::nan("");
      d["objectives"] = objectives;
    }
    py::list g;
    for (std::size_t k = nobj; k < row.fitness.size(); ++k) g.append(row.fitness[k]);
    d["constraints"] = g;
    d["params"] = Params(h.names, row.params);
    py::dict metrics;
    for (const auto& [name, value] : row.metrics) metrics[py::str(name)] = value;
    d["metrics"] = metrics;
    d["wall_time"] = row.wall_time;
    d["reason"] = row.reason;
    out.append(d);
  }
  return out;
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

struct TuneResult {
  json summary;  // summary.json of `petune tune`
  json best;     // best.json: the tuned problem file
  std::string report;
  History history;
  std::vector<double> best_params;  // empty: no evaluation
};

// One writer per journal directory, as `petune tune --out DIR` takes it
// (DIR/.petune-lock): a second run on a journal there, from this process or
// another, is refused at once instead of interleaving its rows with the
// first's. Held until the run has ended.
std::unique_ptr<tuning::RunDirectoryLock> LockJournalDirectory(const std::string& journal) {
  if (journal.empty()) return nullptr;
  std::filesystem::path dir = std::filesystem::path(journal).parent_path();
  if (dir.empty()) dir = ".";
  return std::make_unique<tuning::RunDirectoryLock>(dir.string(), "journal");
}

TuneResult Tune(const Problem& problem, const std::string& spec_text, int threads,
                const std::string& journal, bool resume, std::optional<std::uint64_t> seed,
                std::optional<std::int64_t> budget, py::object progress) {
  const tuning::TuningSpec spec =
      tuning::ParseTuningSpec(io::ParseJsonText(spec_text, "spec"), problem);
  const std::unique_ptr<tuning::RunDirectoryLock> lock = LockJournalDirectory(journal);
  tuning::TuneOptions options;
  options.threads = threads;
  options.journal_path = journal;
  options.resume = resume;
  options.seed = seed;
  options.budget = budget;
  Watch watch(std::move(progress));
  options.stop = [&] { return watch.stopped(); };
  options.cancel = watch.cancel();  // Ctrl-C reaches inside the simulations in flight
  // The progress dict names the latest evaluation's parameters and the best
  // one's: the space decodes x (internal coordinates) to the parameters' units.
  const tuning::ParameterSpace space(problem, spec.parameters);
  std::vector<std::vector<double>> seen;  // by evaluation index
  options.on_evaluation = [&](const tuning::EvaluationRecord& r, const tuning::Progress& p) {
    const auto index = static_cast<std::size_t>(r.index);
    if (seen.size() <= index) seen.resize(index + 1);
    seen[index] = space.External(r.x);
    json params = json::object(), best_params = nullptr;
    for (std::size_t k = 0; k < space.names().size(); ++k)
      params[space.names()[k]] = Number(seen[index][k]);
    if (p.has_best && p.best_index >= 0 && static_cast<std::size_t>(p.best_index) < seen.size()) {
      best_params = json::object();
      const std::vector<double>& b = seen[static_cast<std::size_t>(p.best_index)];
      for (std::size_t k = 0; k < space.names().size() && k < b.size(); ++k)
        best_params[space.names()[k]] = Number(b[k]);
    }
    watch.Progress(
        {{"done", p.done},
         {"budget", p.budget},
         {"replayed", p.replayed},
         {"best_objective", p.has_best ? Number(p.best_objective) : json(nullptr)},
         {"best_feasible", p.best_feasible},
         {"elapsed", p.elapsed},
         {"eta", p.eta},
         {"index", r.index},
         {"status", objectives::EvaluationStatusName(r.detail.evaluation.status)},
         {"objective", r.detail.fitness.empty() ? json(nullptr) : Number(r.detail.fitness[0])},
         {"params", params},
         {"best_index", p.has_best ? json(p.best_index) : json(nullptr)},
         {"best_params", best_params}});
  };
  return watch.Run([&] {
    const tuning::TuneSummary s = tuning::Tune(problem, spec, options);
    TuneResult out;
    out.summary = tuning::TuneSummaryJson(s, spec);
    out.summary["petune_version"] = kVersion;
    out.best = tuning::BestProblemJson(s);
    out.report = tuning::ReportMarkdown(s, spec);
    out.history = MakeHistory(s.optimize.history, space, {"objective"},
                              spec.objective.constraints.size(), options.constraint_tolerance);
    out.best_params = s.best_external;
    return out;
  });
}

struct ParetoResult {
  json front;    // front.json of `petune pareto`
  json summary;  // summary.json
  std::string report;
  History history;
};

ParetoResult Pareto(const Problem& problem, const std::string& spec_text, int threads,
                    const std::string& journal, bool resume, std::optional<std::uint64_t> seed,
                    std::optional<std::int64_t> budget, std::vector<double> reference, bool prune,
                    py::object progress) {
  const tuning::TuningSpec spec =
      tuning::ParseTuningSpec(io::ParseJsonText(spec_text, "spec"), problem);
  // The reference point, checked here to name the keyword (the library's
  // check names the CLI's --reference): one finite number per objective (a
  // NaN made every point fail the comparison and the front empty).
  const std::size_t objectives = spec.objective.objectives.size();
  if (!reference.empty() && objectives > 0 && reference.size() != objectives)
    throw InputError("reference", "expected " + std::to_string(objectives) +
                                      " numbers (one per objective), got " +
                                      std::to_string(reference.size()));
  for (std::size_t k = 0; k < reference.size(); ++k)
    if (!std::isfinite(reference[k]))
      throw InputError("reference[" + std::to_string(k) + "]",
                       "must be a finite number, got " + NonFinite(reference[k]));
  const std::unique_ptr<tuning::RunDirectoryLock> lock = LockJournalDirectory(journal);
  tuning::ParetoOptions options;
  options.threads = threads;
  options.journal_path = journal;
  options.resume = resume;
  options.seed = seed;
  options.budget = budget;
  options.reference = std::move(reference);
  options.prune = prune;
  Watch watch(std::move(progress));
  options.stop = [&] { return watch.stopped(); };
  options.cancel = watch.cancel();
  options.on_generation = [&](const tuning::ParetoProgress& p) {
    watch.Progress({{"generation", p.generation},
                    {"done", p.done},
                    {"budget", p.budget},
                    {"replayed", p.replayed},
                    {"front_size", p.front_size},
                    {"hypervolume", Number(p.hypervolume)},
                    {"elapsed", p.elapsed},
                    {"eta", p.eta}});
  };
  return watch.Run([&] {
    const tuning::ParetoSummary s = tuning::RunPareto(problem, spec, options);
    ParetoResult out;
    out.front = tuning::FrontJson(s, spec);
    out.summary = tuning::ParetoSummaryJson(s);
    out.summary["petune_version"] = kVersion;
    out.report = tuning::ParetoReportMarkdown(s, spec);
    out.history = MakeHistory(s.history, tuning::ParameterSpace(s.start_problem, spec.parameters),
                              s.objective_names, spec.objective.constraints.size(),
                              options.constraint_tolerance);
    return out;
  });
}

// `petune robustness`: the design (a problem file's JSON, as the export
// sources give it) studied over the scenario section of `scenarios_text` (a
// tuning spec or the section alone); robustness.json with the design's
// description, its source and the scenario seed, as the CLI writes it.
json RobustnessJson(const std::string& problem_text, const std::string& what, const json& source,
                    const std::string& scenarios_text, std::optional<long long> count,
                    std::optional<long long> seed, int threads, py::object progress) {
  const Problem design = io::ParseProblem(io::ParseJsonText(problem_text, "problem"));
  objectives::ScenarioFileOptions file;
  file.count = count;
  file.seed = seed;
  file.file_path = "scenarios";
  file.count_path = "count";
  file.seed_path = "seed";
  const objectives::ScenarioOptions scenarios =
      objectives::ReadScenarioFile(io::ParseJsonText(scenarios_text, "scenarios"), design, file);
  Watch watch(std::move(progress));
  objectives::RobustnessOptions options;
  options.threads = threads;
  options.cancel = watch.cancel();  // on Ctrl-C, and when the callback raised
  options.progress = [&](std::int64_t done, std::int64_t total) {
    watch.Progress({{"done", done}, {"total", total}});
    if (watch.stopped()) watch.Cancel();
  };
  // A cancelled study throws Cancelled: Run raises the callback's or the
  // signal handler's exception instead.
  json out = watch.Run([&] {
    return objectives::RobustnessToJson(objectives::StudyRobustness(design, scenarios, options));
  });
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
  const Problem problem = io::ParseProblem(io::ParseJsonText(problem_text, "problem"), parse);
  const design::DesignOptions options =
      spec_text.empty() ? design::DesignOptions{}
                        : design::ParseDesignSpec(io::ParseJsonText(spec_text, "spec"));
  design::DesignSummary s;
  {
    py::gil_scoped_release release;
    s = design::DesignFromTheory(problem, options);
    design::SimulateStartAndDesign(problem, &s);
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
  m.attr("MAX_THREADS") = ThreadPool::kMaxThreads;  // threads: 0 (all cores) to this

  // petune.Error (a RuntimeError); InputError is both a petune.Error and a
  // ValueError, with the attribute `path` (the field, "" when none).
  const py::object error = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
      "petune.Error", "Base of petune's errors (a RuntimeError).", PyExc_RuntimeError, nullptr));
  const py::tuple input_bases = py::make_tuple(error, py::handle(PyExc_ValueError));
  const py::object input_error = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
      "petune.InputError",
      "Invalid input (problem, spec, argument): a petune.Error and a ValueError; .path names "
      "the field (e.g. system.followers[2].A), \"\" when none.",
      input_bases.ptr(), nullptr));
  input_error.attr("path") = "";
  m.attr("Error") = error;
  m.attr("InputError") = input_error;
  m.attr("NumericalError") = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
      "petune.NumericalError",
      "A numerical routine failed (singular Lyapunov equation, SLICOT error, ...).", error.ptr(),
      nullptr));
  py::register_exception_translator(&TranslateErrors);

  py::class_<Problem>(m, "Problem",
                      R"(A validated problem: a leader, N followers, their graph and design.

Made by petune.problem(source) (a path, a dict, keyword sections),
petune.from_state_space(...) or petune.examples.paper(); immutable:
p.set("NAME=VALUE", NAME=value) returns a changed copy.

Read it with len(p) / p.n_followers (N), p.follower(i) (follower i's
plant A, B, C, D, E, F, Cm, Dm, Fm, x0 and design K, L, sigma, ... as numpy
arrays and numbers; i from 0, as the JSON indices), iter(p) (the followers),
p.S, p.v0, p.nv (the leader), p.leader_to and p.edges (the graph, followers
numbered from 1 as in the file), p.T, p.horizon and p.to_dict() (the
complete problem file).)")
      .def_property_readonly(
          "followers", [](const Problem& p) { return p.system.followers.size(); },
          "The number of followers N (an int; p.follower(i) is follower i).")
      .def(
          "to_json", [](const Problem& p) { return io::ProblemToJson(p).dump(); },
          "to_json() -> str: the complete problem file as JSON text.");

  m.def(
      "parse_problem",
      [](const std::string& text) { return io::ParseProblem(io::ParseJsonText(text, "problem")); },
      py::arg("text"), "A Problem from a problem file's JSON text.");
  m.def("load_problem", &io::LoadProblemFile, py::arg("path"), "A Problem from a problem file.");
  m.def("paper_example", &PaperExampleProblem, "The paper's Section 4 example.");
  m.def(
      "apply_overrides",
      [](const Problem& p, const std::vector<std::string>& assignments) {
        json document = io::ProblemToJson(p);
        for (const std::string& a : assignments) io::ApplyOverride(document, a);
        return io::ParseProblem(document);
      },
      py::arg("problem"), py::arg("assignments"),
      "A copy of the problem with --set assignments (\"NAME=VALUE\") applied.");
  m.def(
      "unit_of", [](const std::string& name) { return objectives::UnitOf(name); }, py::arg("name"),
      "The unit of a metric, column or parameter (\"\" when unknown).");
  m.def(
      "certify",
      [](const Problem& p, const std::string& reading, const std::string& file) {
        return ToPython(CertifyJson(p, reading, file));
      },
      py::arg("problem"), py::arg("phi_reading"), py::arg("file"),
      "The certificate of `petune check --json` as a dict.");

  py::class_<Simulation>(m, "Simulation", "One simulation (petune.SimulationResult wraps it).")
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
           [](const Simulation& s) {
             // As `petune simulate --json`: the design's warnings first.
             nlohmann::json out = io::ResultToJson(s.problem, s.result);
             nlohmann::json warnings = s.design_warnings;
             for (const nlohmann::json& w : out["warnings"]) warnings.push_back(w);
             out["warnings"] = std::move(warnings);
             return ToPython(out);
           })
      .def_property_readonly("design_warnings",
                             [](const Simulation& s) { return s.design_warnings; })
      .def_property_readonly("problem", [](const Simulation& s) { return s.problem; })
      .def_property_readonly("round_off_warnings",
                             [](const Simulation& s) {
                               std::vector<std::string> out;
                               for (const RoundOffWarning& w : s.result.warnings)
                                 out.push_back(w.Message());
                               return out;
                             })
      .def_property_readonly("certified",
                             [](const Simulation& s) -> py::object {
                               if (!s.checked) return py::none();
                               return py::bool_(s.certified);
                             })
      .def_property_readonly("certificate", [](const Simulation& s) { return s.certificate; });
  m.def("simulate", &petune::python::Simulate, py::arg("problem"), py::arg("trajectories") = true,
        py::arg("certify") = true,
        "Simulates a Problem; certify: check the design as `petune simulate` does.");

  py::class_<TuneResult>(m, "TuneResult", "A tuning run (petune.TuneResult wraps it).")
      .def_property_readonly("summary", [](const TuneResult& r) { return ToPython(r.summary); })
      .def_property_readonly("best_problem_json", [](const TuneResult& r) { return r.best.dump(); })
      .def_property_readonly("report", [](const TuneResult& r) { return r.report; })
      .def_property_readonly("history",
                             [](const TuneResult& r) { return HistoryList(r.history, true); })
      .def_property_readonly("param_names", [](const TuneResult& r) { return r.history.names; })
      .def_property_readonly("best_params", [](const TuneResult& r) -> py::object {
        if (r.best_params.empty() && !r.history.names.empty()) return py::none();
        return Params(r.history.names, r.best_params);
      });
  m.def("tune", &petune::python::Tune, py::arg("problem"), py::arg("spec"), py::arg("threads"),
        py::arg("journal"), py::arg("resume"), py::arg("seed"), py::arg("budget"),
        py::arg("progress"), "Runs a tuning spec (JSON text); petune.tune is the public face.");

  py::class_<ParetoResult>(m, "ParetoResult", "A Pareto run (petune.ParetoResult wraps it).")
      .def_property_readonly("front", [](const ParetoResult& r) { return ToPython(r.front); })
      .def_property_readonly("front_json", [](const ParetoResult& r) { return r.front.dump(); })
      .def_property_readonly("summary", [](const ParetoResult& r) { return ToPython(r.summary); })
      .def_property_readonly("report", [](const ParetoResult& r) { return r.report; })
      .def_property_readonly("history",
                             [](const ParetoResult& r) { return HistoryList(r.history, false); })
      .def_property_readonly("param_names", [](const ParetoResult& r) { return r.history.names; })
      .def_property_readonly("objective_names",
                             [](const ParetoResult& r) { return r.history.objectives; });
  m.def("pareto", &petune::python::Pareto, py::arg("problem"), py::arg("spec"), py::arg("threads"),
        py::arg("journal"), py::arg("resume"), py::arg("seed"), py::arg("budget"),
        py::arg("reference"), py::arg("prune"), py::arg("progress"),
        "Runs a multi-objective spec (JSON text); petune.pareto is the public face.");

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
      py::arg("count"), py::arg("seed"), py::arg("threads"), py::arg("progress"),
      "robustness.json of `petune robustness --json` as a dict.");
  m.def(
      "design",
      [](const std::string& problem_text, const std::string& spec_text) {
        return ToPython(DesignJson(problem_text, spec_text));
      },
      py::arg("problem"), py::arg("spec"), "The object of `petune design --json` as a dict.");

  m.def(
      "pick_front_point",
      [](const std::string& front_text, const std::string& pick) {
        const json front = json::parse(front_text);
        const json& point = io::PickFrontPoint(front, pick);
        return py::make_tuple(io::PointProblemJson(front, point).dump(),
                              io::PointProvenance(front, point, kVersion).dump());
      },
      py::arg("front"), py::arg("pick"), "(problem JSON, provenance JSON) of a front point.");
  m.def(
      "load_export_source",
      [](const std::string& path, std::optional<std::string> pick) {
        const io::ExportSource s = io::LoadExportSource(path, pick, kVersion);
        return py::make_tuple(s.problem.dump(), s.provenance.dump(), s.what);
      },
      py::arg("path"), py::arg("pick"), "(problem JSON, provenance JSON, what) of a design file.");
  m.def(
      "export_text",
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
      },
      py::arg("problem"), py::arg("provenance"), py::arg("format"),
      "A design as text (json, c-header) or {file name: text} (c).");
}
