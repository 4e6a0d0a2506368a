// libFuzzer target for the run journal as `--resume` reads it: the input
// bytes are written as DIR/run.sqlite and opened with the journal reader
// (Journal::Open, meta(), Load()), i.e. a corrupted or hostile run.sqlite.
//
// Properties (any violation aborts, and libFuzzer keeps the input): no
// crash, no leak, no sanitizer report, and the only exceptions are typed:
// petune::Error, or (until the journal reader wraps them, issue 16 item 8)
// nlohmann's json::exception from a corrupted JSON column. With
// PETUNE_FUZZ_STRICT=1 only petune::Error passes.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/tuning/journal.hpp"

namespace {

std::string g_dir;  // a private directory: the journal and its -wal / -shm files
bool g_verbose = false, g_strict = false;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "petune_fuzz_journal: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

void RemoveJournalFiles() {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    std::remove((g_dir + "/run.sqlite" + suffix).c_str());
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  const char* dir = std::getenv("PETUNE_FUZZ_TMPDIR");
  if (dir == nullptr || *dir == '\0') dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  std::string pattern = std::string(dir) + "/petune_fuzz_journal.XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) Fail("cannot create a directory from " + pattern);
  g_dir = pattern;
  const auto flag = [](const char* name) {
    const char* value = std::getenv(name);
    return value != nullptr && *value != '\0' && *value != '0';
  };
  g_verbose = flag("PETUNE_FUZZ_VERBOSE");
  g_strict = flag("PETUNE_FUZZ_STRICT");
  std::atexit([] {
    RemoveJournalFiles();
    rmdir(g_dir.c_str());
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  RemoveJournalFiles();  // a previous input's WAL must not replay into this one
  const std::string path = g_dir + "/run.sqlite";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) Fail("cannot write " + path);
  }
  try {
    const auto journal = petune::tuning::Journal::Open(path);
    const nlohmann::json meta = journal->meta();
    const std::vector<petune::tuning::EvaluationRecord> records = journal->Load();
    if (g_verbose) {
      std::fprintf(stderr, "opened: %zu meta keys, %zu evaluations\n", meta.size(), records.size());
    }
  } catch (const petune::Error& error) {
    if (g_verbose) std::fprintf(stderr, "petune::Error: %s\n", error.what());
  } catch (const nlohmann::json::exception& error) {
    if (g_strict) Fail(std::string("json exception: ") + error.what());
    if (g_verbose) std::fprintf(stderr, "json exception: %s\n", error.what());
  } catch (const std::exception& error) {
    Fail(std::string("exception other than petune::Error: ") + error.what());
  } catch (...) {
    Fail("exception of unknown type");
  }
  return 0;
}
