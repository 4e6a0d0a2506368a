// A build without the tuning wing (PETUNE_BUILD_TUNING=OFF, scripts/test.sh's
// minimal build): tune and pareto keep their options but answer with the
// unavailable InputError (exit 2), while export --format c still writes a
// controller whose closed loop triggers exactly as `simulate` counts.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "capture.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kPaper = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";

Output Petune(const std::string& args) { return Capture(std::string(PETUNE_EXE) + " " + args); }

class CliWithoutTuning : public ScratchDirectory {
 protected:
  CliWithoutTuning() : ScratchDirectory("petune_cli_without_tuning") {}
};

TEST_F(CliWithoutTuning, TuneAndParetoNameTheMissingOption) {
  for (const std::string command : {"tune", "pareto"}) {
    const Output r =
        Petune(command + " " + kPaper + " --spec " + std::string(PETUNE_SOURCE_DIR) +
               "/examples/paper/" + command + ".json --out " + (dir_ / command).string() + " 2>&1");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("PETUNE_BUILD_TUNING=OFF"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / command)) << "an unavailable command wrote its directory";
  }
  const Output help = Petune("tune --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--budget"), std::string::npos) << help.out;
}

TEST_F(CliWithoutTuning, ExportedControllerTriggersAsSimulateCounts) {
  const std::string sim = (dir_ / "sim").string();
  ASSERT_EQ(Petune("simulate " + kPaper + " --out " + sim).status, 0);
  const fs::path c = dir_ / "c";
  ASSERT_EQ(Petune("export " + sim + " --format c -o " + c.string()).status, 0);
  ExpectLoopTriggersAsSimulate(c,
                               nlohmann::json::parse(Petune("simulate " + kPaper + " --json").out));
}

}  // namespace
