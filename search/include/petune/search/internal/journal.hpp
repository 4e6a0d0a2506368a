// Internal to petune's own targets, not installed (docs/library.md).
// The run journal: one SQLite file per run holding the spec, the problem and
// every evaluation as it completes (decision vector, decoded design,
// metrics, fitness, seed, status, wall time). Each evaluation is its own
// transaction, so a run killed at any moment leaves a consistent prefix
// that Tune(..., resume) replays.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "petune/search/problem.hpp"

struct sqlite3;

namespace petune::tuning {

class Journal {
 public:
  // Creates a new journal (an existing file is replaced) or opens one to
  // resume. Throws petune::Error when SQLite fails.
  static std::unique_ptr<Journal> Create(const std::string& path, const nlohmann::json& meta);
  static std::unique_ptr<Journal> Open(const std::string& path);
  // Throws InputError("--out") when `path` exists but is no regular file (a
  // directory, a symbolic link: never replaced or followed). A run checks
  // this before it removes the previous run's outputs.
  static void RequireJournalPath(const std::string& path);
  // Create's temporary is PATH + this + six random characters (a killed
  // run's leftover is recognised by it).
  static constexpr const char* kJournalTemporarySuffix = ".new-";
  // A run's journal: created with `meta`, or with `resume` opened, checked
  // to hold the same value for every key of `meta` (InputError naming the
  // first that differs) and its evaluations loaded into *replay.
  // `normalise` (optional) maps a stored value to this version's form
  // before the comparison (a problem written before a parameter existed
  // holds no value for it: the default it had then).
  using MetaNormaliser =
      std::function<nlohmann::json(const std::string& key, const nlohmann::json& stored)>;
  static std::unique_ptr<Journal> ForRun(const std::string& path, bool resume,
                                         const nlohmann::json& meta,
                                         std::vector<EvaluationRecord>* replay,
                                         const MetaNormaliser& normalise = {});
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  nlohmann::json meta() const;  // spec, problem, seed, ... as stored
  void SetMeta(const std::string& key, const nlohmann::json& value);
  std::vector<EvaluationRecord> Load() const;
  void Append(const EvaluationRecord& record);
  const std::string& path() const { return path_; }

 private:
  Journal(std::string path, sqlite3* db) : path_(std::move(path)), db_(db) {}
  void Exec(const std::string& sql) const;
  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace petune::tuning
