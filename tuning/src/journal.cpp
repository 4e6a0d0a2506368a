#include "petune/tuning/journal.hpp"

#include <sqlite3.h>

#include <cstdio>
#include <filesystem>

#include "petune/core/errors.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

// JSON has no NaN / inf; metrics use null for them.
json Numbers(const Vector& v) {
  json a = json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? json(x) : json(nullptr));
  return a;
}
Vector FromNumbers(const json& a) {
  Vector v;
  for (const json& x : a)
    v.push_back(x.is_null() ? std::numeric_limits<double>::quiet_NaN() : x.get<double>());
  return v;
}

objectives::EvaluationStatus StatusFromName(const std::string& s) {
  using S = objectives::EvaluationStatus;
  for (S st : {S::kOk, S::kNotConverged, S::kOutOfScope, S::kDiverged, S::kUncertified, S::kInvalid})
    if (s == objectives::EvaluationStatusName(st)) return st;
  return S::kInvalid;
}

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw Error(std::string("journal: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  void Text(int k, const std::string& s) {
    sqlite3_bind_text(stmt_, k, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void Int(int k, std::int64_t v) { sqlite3_bind_int64(stmt_, k, v); }
  void Real(int k, double v) { sqlite3_bind_double(stmt_, k, v); }
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(std::string("journal: ") + sqlite3_errmsg(db_));
  }
  std::string ColumnText(int k) const {
    const unsigned char* t = sqlite3_column_text(stmt_, k);
    return t == nullptr ? std::string() : reinterpret_cast<const char*>(t);
  }
  std::int64_t ColumnInt(int k) const { return sqlite3_column_int64(stmt_, k); }
  double ColumnReal(int k) const { return sqlite3_column_double(stmt_, k); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

sqlite3* OpenDb(const std::string& path, int flags) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw Error("journal " + path + ": " + msg);
  }
  sqlite3_busy_timeout(db, 5000);
  return db;
}

}  // namespace

void Journal::Exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw Error("journal " + path_ + ": " + msg);
  }
}

std::unique_ptr<Journal> Journal::Create(const std::string& path, const json& meta) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
  std::filesystem::remove(path + "-journal", ec);
  std::filesystem::remove(path + "-wal", ec);
  std::filesystem::remove(path + "-shm", ec);
  std::unique_ptr<Journal> j(
      new Journal(path, OpenDb(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE)));
  // Schema and meta in one transaction: a journal without its meta never exists.
  j->Exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
  j->Exec(
      "BEGIN;"
      "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
      "CREATE TABLE evaluations(id INTEGER PRIMARY KEY, x TEXT NOT NULL, parameters TEXT,"
      " metrics TEXT NOT NULL, fitness TEXT NOT NULL, residuals TEXT, status TEXT NOT NULL,"
      " reason TEXT, seed INTEGER NOT NULL, wall_time REAL NOT NULL);");
  for (const auto& [k, v] : meta.items()) j->SetMeta(k, v);
  j->Exec("COMMIT");
  return j;
}

std::unique_ptr<Journal> Journal::Open(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError("--resume", "no journal " + path);
  std::unique_ptr<Journal> j(new Journal(path, OpenDb(path, SQLITE_OPEN_READWRITE)));
  j->Exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
  return j;
}

std::unique_ptr<Journal> Journal::ForRun(const std::string& path, bool resume, const json& meta,
                                         std::vector<EvaluationRecord>* replay) {
  if (!resume) return Create(path, meta);
  std::unique_ptr<Journal> journal = Open(path);
  const json stored = journal->meta();
  for (const auto& [key, value] : meta.items())
    if (!stored.contains(key) || stored[key] != value)
      throw InputError("--resume", "the journal's " + key +
                                       " differs from this run's; resume needs the same "
                                       "problem, spec and seed");
  *replay = journal->Load();
  return journal;
}

Journal::~Journal() { sqlite3_close(db_); }

json Journal::meta() const {
  json out = json::object();
  Statement s(db_, "SELECT key, value FROM meta");
  while (s.Step()) out[s.ColumnText(0)] = json::parse(s.ColumnText(1));
  return out;
}

void Journal::SetMeta(const std::string& key, const json& value) {
  Statement s(db_, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
  s.Text(1, key);
  s.Text(2, value.dump());
  s.Step();
}

std::vector<EvaluationRecord> Journal::Load() const {
  std::vector<EvaluationRecord> out;
  Statement s(db_,
              "SELECT id, x, parameters, metrics, fitness, residuals, status, reason, seed, "
              "wall_time FROM evaluations ORDER BY id");
  while (s.Step()) {
    EvaluationRecord r;
    r.index = s.ColumnInt(0);
    if (r.index != static_cast<std::int64_t>(out.size()))
      throw Error("journal " + path_ + ": evaluation " + std::to_string(out.size()) + " missing");
    r.x = FromNumbers(json::parse(s.ColumnText(1)));
    const std::string params = s.ColumnText(2);
    r.detail.parameters = params.empty() ? json() : json::parse(params);
    const json metrics = json::parse(s.ColumnText(3));
    for (const auto& [k, v] : metrics.items())
      r.detail.evaluation.metrics[k] =
          v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
    r.detail.fitness = FromNumbers(json::parse(s.ColumnText(4)));
    const std::string res = s.ColumnText(5);
    if (!res.empty()) r.detail.residuals = FromNumbers(json::parse(res));
    r.detail.evaluation.status = StatusFromName(s.ColumnText(6));
    r.detail.evaluation.reason = s.ColumnText(7);
    r.seed = static_cast<std::uint64_t>(s.ColumnInt(8));
    r.wall_time = s.ColumnReal(9);
    out.push_back(std::move(r));
  }
  return out;
}

void Journal::Append(const EvaluationRecord& r) {
  json metrics = json::object();
  for (const auto& [k, v] : r.detail.evaluation.metrics)
    metrics[k] = std::isfinite(v) ? json(v) : json(nullptr);
  Statement s(db_,
              "INSERT INTO evaluations(id, x, parameters, metrics, fitness, residuals, status, "
              "reason, seed, wall_time) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.Int(1, r.index);
  s.Text(2, Numbers(r.x).dump());
  s.Text(3, r.detail.parameters.is_null() ? std::string() : r.detail.parameters.dump());
  s.Text(4, metrics.dump());
  s.Text(5, Numbers(r.detail.fitness).dump());
  s.Text(6, r.detail.residuals.empty() ? std::string() : Numbers(r.detail.residuals).dump());
  s.Text(7, objectives::EvaluationStatusName(r.detail.evaluation.status));
  s.Text(8, r.detail.evaluation.reason);
  s.Int(9, static_cast<std::int64_t>(r.seed));
  s.Real(10, r.wall_time);
  s.Step();  // autocommit: one transaction per evaluation
}

}  // namespace petune::tuning
