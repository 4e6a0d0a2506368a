// The end-to-end tests' one way of running a shell command: its standard
// output (append " 2>&1" to the command for stderr too) and exit status.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

struct Output {
  int status;  // the exit status; -1 when killed by a signal
  std::string out;
};

inline Output Capture(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// A fresh directory per test (PREFIX_pid_testname under the temporary
// directory), removed afterwards: the fixture of the end-to-end suites.
class ScratchDirectory : public ::testing::Test {
 protected:
  explicit ScratchDirectory(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + "_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

// The closed loop of an exported C controller (`petune export --format c -o
// DIR`): built with cc (-Werror -pedantic) and run; the number of PETM-A,
// PETM-B and PETM-C trigger lines it prints. A build or run failure is a
// test failure (and the counts are then -1).
inline std::array<int, 3> RunExportedLoop(const std::filesystem::path& dir) {
  const std::string build = "cd " + dir.string() +
                            " && cc -std=c99 -Wall -Wextra -Werror -pedantic -O2 "
                            "petune_controller.c petune_example.c -lm -o loop 2>&1";
  std::array<int, 3> counts{-1, -1, -1};
  if (std::system(build.c_str()) != 0) {
    ADD_FAILURE() << "the exported controller does not build: " << build;
    return counts;
  }
  FILE* pipe = popen((dir / "loop").string().c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "cannot run " << (dir / "loop");
    return counts;
  }
  counts = {0, 0, 0};
  std::array<char, 256> line;
  while (fgets(line.data(), line.size(), pipe) != nullptr)
    if (line[0] >= 'A' && line[0] <= 'C' && line[1] == ' ') ++counts[line[0] - 'A'];
  EXPECT_EQ(pclose(pipe), 0);
  return counts;
}

// The exported controller's closed loop in `dir` (RunExportedLoop) triggers
// PETM-A and PETM-B exactly as often as `simulate --json` (`simulate`) of
// the same design counts, and at least once.
inline void ExpectLoopTriggersAsSimulate(const std::filesystem::path& dir,
                                         const nlohmann::json& simulate) {
  const std::array<int, 3> counts = RunExportedLoop(dir);
  int a = 0, b = 0;
  for (int n : simulate["events"]["petm_a"]) a += n;
  for (int n : simulate["events"]["petm_b"]) b += n;
  EXPECT_EQ(counts[0], a);
  EXPECT_EQ(counts[1], b);
  EXPECT_GT(a + b, 0);
}
