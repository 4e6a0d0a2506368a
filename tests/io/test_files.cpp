// io::WriteFileAtomically: the target holds the old or the complete new text,
// and no temporary file is left behind, whether the write succeeds or fails.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/io/internal/files.hpp"

namespace petune::io {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("petune_files_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::size_t Entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), {}));
  }
  fs::path dir_;
};

TEST_F(AtomicFile, ReplacesTheWholeFileAndLeavesNoTemporary) {
  const fs::path file = dir_ / "out.csv";
  std::ofstream(file) << "an old and much longer text than the new one\n";
  WriteFileAtomically(file.string(), std::string("a,b\n1,2\n"));
  EXPECT_EQ(Read(file), "a,b\n1,2\n");
  WriteFileAtomically(file.string(), [](std::ostream& out) { out << 0.1 << "\n"; });
  EXPECT_EQ(Read(file), "0.10000000000000001\n");  // full precision
  EXPECT_EQ(Entries(), 1u);
}

TEST_F(AtomicFile, FailureKeepsTheOldFileAndNamesIt) {
  // The target is a directory: the rename fails after the data was written.
  const fs::path target = dir_ / "busy";
  fs::create_directories(target / "inside");
  try {
    WriteFileAtomically(target.string(), std::string("text"));
    FAIL() << "expected petune::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(target / "inside"));
  EXPECT_EQ(Entries(), 1u);  // no temporary file left
  // A directory that does not exist: nothing to write into.
  EXPECT_THROW(WriteFileAtomically((dir_ / "no" / "such.txt").string(), std::string("x")), Error);
  EXPECT_EQ(Entries(), 1u);
}

// Issue 31, item 4: the temporary was PATH.tmp-PID, and a symbolic link
// planted at that name had its target overwritten (and then became PATH).
// Now the temporary's name is unpredictable and created exclusively: the
// planted link and its target stay as they were, PATH is a new file with
// the umask's permissions.
TEST_F(AtomicFile, DoesNotFollowALinkAtAGuessableName) {
  const fs::path victim = dir_ / "victim.txt";
  std::ofstream(victim) << "precious\n";
  const fs::path target = dir_ / "best.json";
  const fs::path planted = dir_ / ("best.json.tmp-" + std::to_string(getpid()));
  fs::create_symlink(victim, planted);
  WriteFileAtomically(target.string(), std::string("{}\n"));
  EXPECT_EQ(Read(victim), "precious\n");
  EXPECT_TRUE(fs::is_symlink(planted));
  EXPECT_FALSE(fs::is_symlink(target));
  EXPECT_EQ(Read(target), "{}\n");
  const mode_t mask = ::umask(022);
  ::umask(mask);
  const auto perms = fs::status(target).permissions();
  EXPECT_EQ(static_cast<mode_t>(perms) & 0777, 0666 & ~mask);
  EXPECT_EQ(Entries(), 3u);  // victim, the planted link, the target: no temporary
}

}  // namespace
}  // namespace petune::io
