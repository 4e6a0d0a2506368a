// libFuzzer target for the run journal as `--resume` reads it: the input
// bytes are written as DIR/run.sqlite and opened with the journal reader
// (Journal::Open, meta(), Load()), i.e. a corrupted or hostile run.sqlite.
//
// Properties (any violation aborts, and libFuzzer keeps the input): no
// crash, no leak, no sanitizer report, and no exception other than
// petune::Error (the reader names a malformed JSON column in its own words,
// never with the JSON library's exception).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "petune/core/errors.hpp"
#include "petune/search/internal/journal.hpp"

namespace {

std::string g_dir;  // a private directory: the journal and its -wal / -shm files

void RemoveJournalFiles() {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    std::remove((g_dir + "/run.sqlite" + suffix).c_str());
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  g_dir = petune_fuzz::TemporaryPath("petune_fuzz_journal", true);
  petune_fuzz::g_verbose = petune_fuzz::EnvironmentFlag("PETUNE_FUZZ_VERBOSE");
  std::atexit([] {
    RemoveJournalFiles();
    rmdir(g_dir.c_str());
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  RemoveJournalFiles();  // a previous input's WAL must not replay into this one
  const std::string path = g_dir + "/run.sqlite";
  petune_fuzz::WriteInput(path, {reinterpret_cast<const char*>(data), size});
  petune_fuzz::Only<petune::Error>("Journal", [&] {
    const auto journal = petune::tuning::Journal::Open(path);
    const nlohmann::json meta = journal->meta();
    const std::vector<petune::tuning::EvaluationRecord> records = journal->Load();
    if (petune_fuzz::g_verbose)
      std::fprintf(stderr, "opened: %zu meta keys, %zu evaluations\n", meta.size(), records.size());
  });
  return 0;
}
