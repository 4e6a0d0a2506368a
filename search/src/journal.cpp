#include "petune/search/internal/journal.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "petune/core/errors.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

// SQLite failed for want of room or a working disk (full, a file-size limit,
// an I/O error), not because of what the file holds: --resume must not call
// such a journal damaged.
struct StorageError : Error {
  using Error::Error;
};

// Error (StorageError for the storage's failures) with SQLite's message and,
// when the system gave one, its reason.
[[noreturn]] void ThrowSqlite(sqlite3* db, const std::string& prefix) {
  const std::string message = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
  const int code = db != nullptr ? (sqlite3_errcode(db) & 0xff) : SQLITE_NOMEM;
  const int system = db != nullptr ? sqlite3_system_errno(db) : 0;
  if (code == SQLITE_FULL || code == SQLITE_IOERR || code == SQLITE_CANTOPEN ||
      code == SQLITE_READONLY || system == ENOSPC || system == EFBIG || system == EDQUOT)
    throw StorageError(prefix + message +
                       (system != 0 ? std::string(" (") + std::strerror(system) + ")" : ""));
  throw Error(prefix + message);
}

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
  for (S st :
       {S::kOk, S::kNotConverged, S::kOutOfScope, S::kDiverged, S::kUncertified, S::kInvalid})
    if (s == objectives::EvaluationStatusName(st)) return st;
  throw Error("unknown status '" + s + "'");
}

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) ThrowSqlite(db, "journal: ");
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
    ThrowSqlite(db_, "journal: ");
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
    struct Closer {
      sqlite3* db;
      ~Closer() { sqlite3_close(db); }
    } closer{db};
    ThrowSqlite(db, "journal " + path + ": ");
  }
  sqlite3_busy_timeout(db, 5000);
  return db;
}

// What went wrong, in words: our "journal PATH: " prefix dropped (meta() and
// Load() already turn the JSON library's errors into such messages).
std::string PlainReason(const std::string& what) {
  const std::size_t colon = what.find(": ");
  if (what.rfind("journal", 0) == 0 && colon != std::string::npos) return what.substr(colon + 2);
  return what;
}

// A stored list of numbers (null for NaN); anything else is damage.
Vector StoredNumbers(const std::string& text, const char* column) {
  const json a = json::parse(text);
  if (!a.is_array()) throw Error(std::string("column ") + column + " is not a list of numbers");
  for (const json& x : a)
    if (!x.is_null() && !x.is_number())
      throw Error(std::string("column ") + column + " is not a list of numbers");
  return FromNumbers(a);
}

}  // namespace

void Journal::Exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    sqlite3_free(err);  // the same text as sqlite3_errmsg
    ThrowSqlite(db_, "journal " + path_ + ": ");
  }
}

std::unique_ptr<Journal> Journal::Create(const std::string& path, const json& meta) {
  // Built under a temporary name and renamed over `path` when complete:
  // whenever the run is killed, `path` is either the previous file or a
  // journal with its schema and meta (never an empty database that --resume
  // cannot open). Rollback-journal mode while building, so that the one file
  // holds everything at the rename; WAL once it is in place.
  // The temporary is a new file of an unpredictable name (mkstemp), which
  // SQLite takes as an empty database; no link is followed.
  RequireJournalPath(path);
  std::string temporary = path + kJournalTemporarySuffix + "XXXXXX";
  const int fd = ::mkostemp(temporary.data(), O_CLOEXEC);
  if (fd < 0) throw Error("journal " + path + ": cannot create it (" + std::strerror(errno) + ")");
  ::close(fd);
  std::error_code ec;
  {
    Journal building(temporary, OpenDb(temporary, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOFOLLOW));
    building.Exec(
        "BEGIN;"
        "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
        "CREATE TABLE evaluations(id INTEGER PRIMARY KEY, x TEXT NOT NULL, parameters TEXT,"
        " metrics TEXT NOT NULL, fitness TEXT NOT NULL, residuals TEXT, status TEXT NOT NULL,"
        " reason TEXT, seed INTEGER NOT NULL, wall_time REAL NOT NULL);");
    for (const auto& [k, v] : meta.items()) building.SetMeta(k, v);
    building.Exec("COMMIT");
  }
  // The previous run's WAL files belong to the file being replaced.
  for (const char* suffix : {"-journal", "-wal", "-shm"})
    std::filesystem::remove(path + suffix, ec);
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    const std::string why = ec.message();  // before remove() resets ec
    for (const char* suffix : {"", "-journal"}) std::filesystem::remove(temporary + suffix, ec);
    throw Error("journal " + path + ": cannot create it (" + why + ")");
  }
  std::unique_ptr<Journal> j(
      new Journal(path, OpenDb(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOFOLLOW)));
  j->Exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
  return j;
}

void Journal::RequireJournalPath(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::symlink_status(path, ec);
  if (ec || status.type() == std::filesystem::file_type::not_found ||
      status.type() == std::filesystem::file_type::regular)
    return;
  const char* kind = status.type() == std::filesystem::file_type::symlink ? "a symbolic link"
                     : status.type() == std::filesystem::file_type::directory
                         ? "a directory"
                         : "not a regular file";
  throw InputError("--out", path + " is " + kind +
                                ", not a journal; petune does not follow links or replace "
                                "directories in a run directory (remove it or choose another "
                                "directory)");
}

std::unique_ptr<Journal> Journal::Open(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec)))
    throw InputError("--resume", "no journal " + path);
  const auto type = std::filesystem::symlink_status(path, ec).type();
  if (type == std::filesystem::file_type::symlink)
    throw InputError("--resume", path +
                                     " is a symbolic link; petune does not follow links in a "
                                     "run directory");
  if (type != std::filesystem::file_type::regular)
    throw InputError("--resume", path + " is not a regular file");
  std::unique_ptr<Journal> j(
      new Journal(path, OpenDb(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOFOLLOW)));
  j->Exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
  return j;
}

std::unique_ptr<Journal> Journal::ForRun(const std::string& path, bool resume, const json& meta,
                                         std::vector<EvaluationRecord>* replay,
                                         const MetaNormaliser& normalise) {
  if (!resume) return Create(path, meta);
  std::unique_ptr<Journal> journal;
  json stored;
  try {
    journal = Open(path);
    stored = journal->meta();
    if (!stored.contains("format")) throw Error("it has no format entry");
  } catch (const InputError&) {
    throw;
  } catch (const StorageError& e) {
    // WAL mode: what SQLite could not write never reached the journal.
    throw Error("--resume: cannot open the journal " + path +
                " for writing: " + PlainReason(e.what()) +
                "; the journal is not damaged: make room (or raise the file-size limit) and "
                "resume again");
  } catch (const std::exception& e) {
    // A damaged file or not a journal: bad input to --resume, said plainly
    // (not SQLite's or the JSON library's own text alone).
    throw InputError("--resume", "cannot read the journal " + path +
                                     ": it is damaged or not a petune journal (" +
                                     PlainReason(e.what()) + ")");
  }
  for (const auto& [key, value] : meta.items())
    if (!stored.contains(key) || (normalise ? normalise(key, stored[key]) : stored[key]) != value)
      throw InputError("--resume", "the journal's " + key +
                                       " differs from this run's; resume needs the same "
                                       "problem, spec and seed");
  try {
    *replay = journal->Load();
  } catch (const std::exception& e) {
    throw InputError("--resume", "cannot read the evaluations of the journal " + path +
                                     ": it is damaged (" + PlainReason(e.what()) + ")");
  }
  return journal;
}

Journal::~Journal() { sqlite3_close(db_); }

json Journal::meta() const {
  json out = json::object();
  Statement s(db_, "SELECT key, value FROM meta");
  while (s.Step()) {
    const std::string key = s.ColumnText(0);
    try {
      out[key] = json::parse(s.ColumnText(1));
    } catch (const json::exception&) {
      throw Error("journal " + path_ + ": meta entry '" + key + "' is malformed");
    }
  }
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
  while (s.Step()) try {
      EvaluationRecord r;
      r.index = s.ColumnInt(0);
      if (r.index != static_cast<std::int64_t>(out.size()))
        throw Error("journal " + path_ + ": evaluation " + std::to_string(out.size()) + " missing");
      r.x = StoredNumbers(s.ColumnText(1), "x");
      const std::string params = s.ColumnText(2);
      r.detail.parameters = params.empty() ? json() : json::parse(params);
      const json metrics = json::parse(s.ColumnText(3));
      if (!metrics.is_object()) throw Error("column metrics is not an object");
      for (const auto& [k, v] : metrics.items()) {
        if (!v.is_null() && !v.is_number()) throw Error("metric " + k + " is not a number");
        r.detail.evaluation.metrics[k] =
            v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
      }
      r.detail.fitness = StoredNumbers(s.ColumnText(4), "fitness");
      const std::string res = s.ColumnText(5);
      if (!res.empty()) r.detail.residuals = StoredNumbers(res, "residuals");
      r.detail.evaluation.status = StatusFromName(s.ColumnText(6));
      r.detail.evaluation.reason = s.ColumnText(7);
      r.seed = static_cast<std::uint64_t>(s.ColumnInt(8));
      r.wall_time = s.ColumnReal(9);
      out.push_back(std::move(r));
    } catch (const json::exception&) {
      // The JSON library's own text says nothing to a user: where, in words.
      throw Error("journal " + path_ + ": evaluation " + std::to_string(out.size()) +
                  ": a stored value is malformed");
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
