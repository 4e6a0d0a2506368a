// The problem file: the bundled examples, exact round trips, and one test per
// kind of input error with the exact JSON path it must name (one file: a
// catalogue of error cases, one short test each).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "io_test_helpers.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::io {
namespace {

using nlohmann::json;
using testing::ExamplePath;
using testing::ExpectIdentical;
using testing::ExpectInputError;
using testing::ExpectParseError;
using testing::Heterogeneous;
using testing::Paper;

// A file in the test's temporary directory, removed at the end of the test.
class TempFile {
 public:
  // `tag` tells apart several files of one test.
  explicit TempFile(const std::string& contents, const std::string& tag = "")
      : path_((std::filesystem::temp_directory_path() /
               ("petune_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + tag +
                ".json"))
                  .string()) {
    std::ofstream(path_) << contents;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// --- the bundled examples -------------------------------------------------

TEST(ProblemCompare, NamesEachDifferingField) {
  const Problem a = PaperExampleProblem();
  EXPECT_TRUE(testing::Differences(a, a).empty());
  Problem b = a;
  b.design.followers[2].iota_psi_bar = 1e-3;
  b.system.followers[0].D(0, 0) = -0.0;  // equal to 0.0, other bits
  b.simulation.initial.resize(1);        // empty estimates (0x0) vs none
  const std::vector<std::string> d = testing::Differences(a, b);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_NE(d[0].find("follower 1 D(0,0)"), std::string::npos) << d[0];
  EXPECT_NE(d[1].find("design 3 iota_psi_bar"), std::string::npos) << d[1];
  EXPECT_NE(d[2].find("initial_estimates count"), std::string::npos) << d[2];
  Problem c = a;
  c.design.followers[0].K.resize(2, 1);
  ASSERT_EQ(testing::Differences(a, c).size(), 1u);
  EXPECT_NE(testing::Differences(a, c)[0].find("design 1 K: shape 1x2 vs 2x1"), std::string::npos);
}

TEST(ProblemFile, PaperExampleFileIsThePaperExample) {
  ExpectIdentical(LoadProblemFile(ExamplePath("paper")), PaperExampleProblem());
}

TEST(ProblemFile, HeterogeneousExampleParses) {
  const Problem problem = LoadProblemFile(ExamplePath("heterogeneous"));
  ASSERT_EQ(problem.system.N(), 3);
  const FollowerModel& second = problem.system.followers[1];
  EXPECT_EQ(second.n(), 3);
  EXPECT_EQ(second.m(), 2);
  EXPECT_EQ(second.ne(), 2);
  EXPECT_EQ(second.ny(), 2);
  EXPECT_EQ(second.E, Eigen::MatrixXd::Zero(3, 2));  // defaulted
  EXPECT_EQ(second.Dm, Eigen::MatrixXd::Zero(2, 2));
  EXPECT_EQ(problem.design.followers[1].K.rows(), 2);
  EXPECT_EQ(problem.design.followers[1].K.cols(), 3);
  EXPECT_EQ(problem.design.followers[1].L.rows(), 3);
  EXPECT_EQ(problem.design.followers[1].L.cols(), 2);
  EXPECT_EQ(problem.system.graph.edges, (std::vector<std::array<int, 2>>{{1, 2}, {2, 3}}));
}

// Only system is required: everything else takes the paper's values.
TEST(ProblemFile, DefaultsAreThePapersValues) {
  json document = Paper();
  document.erase("design");
  document.erase("simulation");
  ExpectIdentical(ParseProblem(document), PaperExampleProblem());
}

TEST(ProblemFile, OptionalFollowerMatricesDefaultToZero) {
  json document = Paper();
  const Problem problem = ParseProblem(document);
  const FollowerModel& f = problem.system.followers[0];
  EXPECT_EQ(f.D, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(f.E, Eigen::MatrixXd::Zero(2, 2));
  EXPECT_EQ(f.Dm, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(f.Fm, Eigen::MatrixXd::Zero(1, 2));
}

// A design.followers entry overrides design.NAME, which overrides the default.
TEST(ProblemFile, PerFollowerValuesOverrideSharedValues) {
  json document = Paper();
  document["design"]["sigma"] = 0.5;
  document["design"]["followers"] =
      json::array({json::object(), {{"sigma", 0.25}}, json::object(), {{"iota_psi", 3}}});
  const Problem problem = ParseProblem(document);
  EXPECT_EQ(problem.design.followers[0].sigma, 0.5);
  EXPECT_EQ(problem.design.followers[1].sigma, 0.25);
  EXPECT_EQ(problem.design.followers[2].sigma, 0.5);
  EXPECT_EQ(problem.design.followers[3].sigma, 0.5);
  EXPECT_EQ(problem.design.followers[3].iota_psi, 3.0);
  EXPECT_EQ(problem.design.followers[0].iota_psi, 2.0);
  EXPECT_EQ(problem.design.followers[2].K, (Eigen::MatrixXd(1, 2) << -5, -5).finished());
}

TEST(ProblemFile, InitialEstimatesOneObjectForAll) {
  json document = Paper();
  document["simulation"]["initial_estimates"] = {{"v_hat", {0.1, 0.2}}};
  const Problem problem = ParseProblem(document);
  ASSERT_EQ(problem.simulation.initial.size(), 4u);
  for (const InitialEstimates& estimates : problem.simulation.initial) {
    EXPECT_EQ(estimates.v_hat, (Eigen::VectorXd(2) << 0.1, 0.2).finished());
    EXPECT_EQ(estimates.S_hat.size(), 0);  // empty = zero
  }
}

// --- round trips -----------------------------------------------------------

void ExpectRoundTrip(const Problem& problem) {
  const json document = ProblemToJson(problem);
  ExpectIdentical(ParseProblem(document), problem);
  // Through text too: that is what an exported file goes through.
  ExpectIdentical(ParseProblem(json::parse(document.dump(2))), problem);
}

TEST(RoundTrip, PaperExample) { ExpectRoundTrip(PaperExampleProblem()); }

TEST(RoundTrip, HeterogeneousExample) {
  ExpectRoundTrip(LoadProblemFile(ExamplePath("heterogeneous")));
}

TEST(RoundTrip, PerFollowerDesignAndAwkwardDoubles) {
  Problem problem = PaperExampleProblem();
  problem.system.followers[2].E(0, 1) = 0.1 + 0.2;  // 0.30000000000000004
  problem.system.followers[1].x0(0) = -0.0;
  problem.system.leader.v0(1) = 1.0 / 3.0;
  problem.design.mu1 = 2.718281828459045;
  problem.design.petm_c = true;
  problem.design.T = 1e-3 / 7.0;
  for (std::size_t i = 0; i < problem.design.followers.size(); ++i) {
    FollowerDesign& d = problem.design.followers[i];
    d.sigma = 0.1 * static_cast<double>(i);
    d.rho = 1.0 - 0.3 * static_cast<double>(i) / 7.0;
    d.Ts = 0.01 + 1e-17 * static_cast<double>(i);
    d.iota_S = 5e-324;  // smallest subnormal
    d.gamma_S = std::nextafter(1.0, 2.0);
    d.iota_psi_bar = 1e-3 * static_cast<double>(i);
    d.iota_omega_bar = 0.02;
    d.K(0, 0) = -5.0 - static_cast<double>(i) / 3.0;
    d.L(1, 0) = -1e300;
  }
  problem.simulation.horizon = 20.5;
  problem.simulation.trigger_rule = TriggerRule::kAnd;
  problem.simulation.observer_input = ObserverInput::kOmega;
  problem.simulation.petm_b_signal = PetmBSignal::kOutput;
  problem.simulation.max_step = 0.001;
  problem.simulation.final_window = 0.0;
  problem.simulation.initial.resize(4);
  problem.simulation.initial[0].v_hat = (Eigen::VectorXd(2) << 0.9, -0.5).finished();
  problem.simulation.initial[1].S_hat = (Eigen::MatrixXd(2, 2) << 0, 1, -1, 0).finished();
  problem.simulation.initial[2].X_hat = (Eigen::MatrixXd(2, 2) << 1, 0, 0, 1).finished();
  problem.simulation.initial[3].U_hat = (Eigen::MatrixXd(1, 2) << -1, 0.3).finished();
  problem.simulation.initial[3].x_hat = (Eigen::VectorXd(2) << 0.7, 0.8).finished();
  problem.theory.zeta2 = 0.0;
  problem.theory.derive_zeta2 = true;
  ExpectRoundTrip(problem);
}

TEST(RoundTrip, ExportIsCompleteAndExplicit) {
  const json document = ProblemToJson(PaperExampleProblem());
  for (const char* section : {"system", "design", "simulation", "theory"}) {
    EXPECT_TRUE(document.contains(section)) << section;
  }
  ASSERT_TRUE(document["design"]["followers"].is_array());
  ASSERT_EQ(document["design"]["followers"].size(), 4u);
  for (const json& entry : document["design"]["followers"]) {
    for (const char* key :
         {"K", "L", "sigma", "rho", "Ts", "iota_S", "gamma_S", "iota_v", "gamma_v", "iota_psi",
          "gamma_psi", "iota_psi_bar", "iota_omega", "gamma_omega", "iota_omega_bar"}) {
      EXPECT_TRUE(entry.contains(key)) << key;
    }
  }
  for (const char* key : {"D", "E", "Dm", "Fm"}) {
    EXPECT_TRUE(document["system"]["followers"][0].contains(key)) << key;
  }
  EXPECT_EQ(document["simulation"]["trigger_rule"], "or");
  EXPECT_EQ(document["simulation"]["observer_input"], "applied");
  EXPECT_EQ(document["simulation"]["petm_b_signal"], "psi");
  EXPECT_FALSE(document["simulation"].contains("initial_estimates"));  // all zero
}

TEST(RoundTrip, EmptyInitialEstimatesWithRows) {
  // Found by fuzz/fuzz_problem.cpp: [[]] is an empty (= zero) estimate like
  // [], but parsed as 1x0 it came back from the export (which omits empty
  // estimates) as 0x0.
  json document = Paper();
  document["simulation"]["initial_estimates"] = {{"S_hat", json::array({json::array()})},
                                                 {"X_hat", {json::array(), json::array()}},
                                                 {"U_hat", json::array({json::array()})}};
  const Problem problem = ParseProblem(document);
  for (const InitialEstimates& estimates : problem.simulation.initial) {
    EXPECT_EQ(estimates.S_hat.rows(), 0);
    EXPECT_EQ(estimates.X_hat.rows(), 0);
    EXPECT_EQ(estimates.U_hat.rows(), 0);
  }
  ExpectRoundTrip(problem);
}

// --- structural errors -------------------------------------------------------

TEST(ParseErrors, DocumentNotAnObject) {
  ExpectParseError(json::array(), "", "must be a JSON object, got array");
}

TEST(ParseErrors, MissingRequiredKeys) {
  json document = Paper();
  document.erase("system");
  ExpectParseError(document, "system", "required");

  document = Paper();
  document["system"]["followers"][1].erase("C");
  ExpectParseError(document, "system.followers[1].C", "required");

  document = Paper();
  document["system"]["leader"].erase("v0");
  ExpectParseError(document, "system.leader.v0", "required");

  document = Paper();
  document["system"]["graph"].erase("leader_to");
  ExpectParseError(document, "system.graph.leader_to", "required");

  document = Paper();
  document["system"]["followers"] = json::array();
  ExpectParseError(document, "system.followers", "at least one follower");
}

TEST(ParseErrors, UnknownKeySuggestsCloseName) {
  json document = Paper();
  document["design"]["iota_s"] = 2;
  const std::string message =
      ExpectParseError(document, "design.iota_s", "unknown key (did you mean iota_S");
  EXPECT_EQ(message.find('\n'), std::string::npos);

  document = Paper();
  document["simulaton"] = json::object();
  ExpectParseError(document, "simulaton", "did you mean simulation?");

  document = Paper();
  document["system"]["followers"][2]["Q"] = {{1}};
  ExpectParseError(document, "system.followers[2].Q", "unknown key");

  document = Paper();
  document["design"]["followers"]["Kappa"] = 3;  // kappa is shared-only
  ExpectParseError(document, "design.followers.Kappa", "unknown key");

  document = Paper();
  document["design"]["followers"]["mu1"] = 3;
  ExpectParseError(document, "design.followers.mu1",
                   "shared by all followers; set it as design.mu1");

  document = Paper();
  document["theory"] = {{"zeta4", 1}};
  ExpectParseError(document, "theory.zeta4", "did you mean zeta1");
}

TEST(ParseErrors, UnknownKeyWithControlCharactersIsNamedOnOneLine) {
  // Found by fuzz/fuzz_problem.cpp: a key "observer_t\nohminput" (an escaped
  // newline in the JSON text) put a line break into the message.
  json document = Paper();
  document["simulation"]["observer_t\nohm\x01input"] = 1;
  ExpectParseError(document, "simulation.observer_t\\nohm\\x01input", "unknown key");
}

TEST(ParseErrors, WrongJsonTypes) {
  json document = Paper();
  document["design"]["mu1"] = "3";
  ExpectParseError(document, "design.mu1", "expected a number, got string");

  document = Paper();
  document["design"]["petm_c"] = 1;
  ExpectParseError(document, "design.petm_c", "expected true or false, got number");

  document = Paper();
  document["system"]["followers"][0]["A"][0][1] = nullptr;
  ExpectParseError(document, "system.followers[0].A[0][1]", "expected a number, got null");

  document = Paper();
  document["system"]["followers"][0]["C"] = {1, 0};  // a flat array is not a matrix
  ExpectParseError(document, "system.followers[0].C", "got a flat array");

  document = Paper();
  document["system"]["followers"][3]["x0"] = {{0.8}, {0.8}};  // nor is a column a vector
  ExpectParseError(document, "system.followers[3].x0", "flat array");

  document = Paper();
  document["design"] = json::array();
  ExpectParseError(document, "design", "expected an object, got array");

  document = Paper();
  document["design"]["followers"] = 3;
  ExpectParseError(document, "design.followers", "an object (for all followers) or an array");
}

TEST(ParseErrors, NonFiniteNumber) {
  json document = Paper();
  document["design"]["kappa"] = std::numeric_limits<double>::quiet_NaN();
  ExpectParseError(document, "design.kappa", "finite");

  document = Paper();
  document["system"]["leader"]["S"][0][0] = std::numeric_limits<double>::infinity();
  ExpectParseError(document, "system.leader.S[0][0]", "finite");
}

TEST(ParseErrors, RaggedMatrixNamesTheRow) {
  json document = Paper();
  document["system"]["followers"][0]["A"] = {{0, 1}, {0}};
  ExpectParseError(document, "system.followers[0].A[1]", "ragged matrix");
}

TEST(ParseErrors, WrongShape) {
  json document = Paper();
  document["system"]["followers"][2]["A"] = {{0, 1, 0}, {0, -0.5, 0}};
  ExpectParseError(document, "system.followers[2].A", "expected 2x2, got 2x3");

  document = Paper();
  document["system"]["followers"][0]["B"] = {{0}, {1}, {2}};
  ExpectParseError(document, "system.followers[0].B", "expected 2x1, got 3x1");

  document = Paper();
  document["system"]["followers"][1]["E"] = {{0, 0}};
  ExpectParseError(document, "system.followers[1].E", "expected 2x2, got 1x2");

  document = Paper();
  document["system"]["followers"][1]["x0"] = {0.1, 0.3, 0.0};
  ExpectParseError(document, "system.followers[1].x0", "expected 2 entries, got 3");

  document = Paper();
  document["system"]["leader"]["v0"] = {0.9};
  ExpectParseError(document, "system.leader.v0", "expected 2 entries, got 1");

  document = Paper();
  document["design"]["followers"]["K"] = {{-5, -5, 0}};
  ExpectParseError(document, "design.followers.K", "expected 1x2, got 1x3");

  document = Paper();
  document["design"]["followers"] =
      json::array({json::object(), json::object(), {{"L", {{-5}}}}, json::object()});
  ExpectParseError(document, "design.followers[2].L", "expected 2x1, got 1x1");
}

TEST(ParseErrors, WrongEnumString) {
  json document = Paper();
  document["simulation"]["trigger_rule"] = "xor";
  ExpectParseError(document, "simulation.trigger_rule", R"(expected "or" or "and", got "xor")");

  document = Paper();
  document["simulation"]["observer_input"] = 1;
  ExpectParseError(document, "simulation.observer_input", "got number");

  document = Paper();
  document["simulation"]["petm_b_signal"] = "Psi";
  ExpectParseError(document, "simulation.petm_b_signal", R"("psi" or "output")");
}

// --- range errors (petune::Validate), reported where the file sets the value --

TEST(ParseErrors, NegativeOrZeroPeriods) {
  json document = Paper();
  document["design"]["T"] = -0.01;
  ExpectParseError(document, "design.T", "must be > 0, got -0.01");

  document = Paper();
  document["design"]["followers"]["Ts"] = 0;
  ExpectParseError(document, "design.followers.Ts", "must be > 0, got 0");

  document = Paper();
  document["design"]["followers"] =
      json::array({json::object(), json::object(), {{"Ts", -1}}, json::object()});
  ExpectParseError(document, "design.followers[2].Ts", "must be > 0");

  document = Paper();
  document["simulation"]["horizon"] = 0;
  ExpectParseError(document, "simulation.horizon", "must be > 0");

  document = Paper();
  document["simulation"]["max_step"] = -1e-3;
  ExpectParseError(document, "simulation.max_step", "must be > 0");
}

TEST(ParseErrors, ZeroGain) {
  json document = Paper();
  document["design"]["mu1"] = 0;
  ExpectParseError(document, "design.mu1", "must be > 0, got 0");

  document = Paper();
  document["design"]["kappa"] = -30;
  ExpectParseError(document, "design.kappa", "must be > 0");
}

TEST(ParseErrors, NegativeThresholdAtItsSharedPath) {
  json document = Paper();
  document["design"]["gamma_S"] = -1;
  ExpectParseError(document, "design.gamma_S", "must be >= 0, got -1");

  document = Paper();
  document["design"]["iota_omega_bar"] = -0.001;
  ExpectParseError(document, "design.iota_omega_bar", "must be >= 0");

  // Zero is allowed (a constant or no threshold).
  document = Paper();
  document["design"]["gamma_psi"] = 0;
  document["design"]["iota_v"] = 0;
  EXPECT_NO_THROW((void)ParseProblem(document));
}

TEST(ParseErrors, TheoryConstants) {
  json document = Paper();
  document["theory"] = {{"zeta1", 0}};
  ExpectParseError(document, "theory.zeta1", "must be > 0");
  document["theory"] = {{"zeta2", 0}, {"derive_zeta2", true}};
  EXPECT_NO_THROW((void)ParseProblem(document));
  document["theory"] = {{"derive_zeta2", "yes"}};
  ExpectParseError(document, "theory.derive_zeta2", "expected true or false");
}

TEST(ParseErrors, RhoMustBeZeroWhenErrorAndMeasurementDiffer) {
  json document = Heterogeneous();
  document["system"]["followers"][1]["Cm"] = {{1, 0, 0}};  // ny = 1, ne = 2
  document["design"]["followers"][1]["L"] = {{-5}, {-6}, {0}};
  ExpectParseError(document, "design.rho", "must be 0 when e and y_m differ in size");
  document["design"]["followers"][1]["rho"] = 0;
  EXPECT_NO_THROW((void)ParseProblem(document));
}

TEST(ParseErrors, GainsRequiredForFollowersNotShapedLikeThePapers) {
  json document = Heterogeneous();
  document["design"]["followers"][1].erase("K");
  ExpectParseError(document, "design.followers[1].K", "required for this plant");
  document = Heterogeneous();
  document["design"]["followers"][1].erase("L");
  ExpectParseError(document, "design.followers[1].L", "required");
}

TEST(ParseErrors, GraphFollowerOutOfRange) {
  json document = Paper();
  document["system"]["graph"]["edges"][3] = {3, 5};
  ExpectParseError(document, "system.graph.edges[3]", "follower 5 does not exist (N = 4)");

  document = Paper();
  document["system"]["graph"]["leader_to"] = {1, 0};
  ExpectParseError(document, "system.graph.leader_to[1]", "follower 0 does not exist (N = 4)");
}

TEST(ParseErrors, GraphSelfLoopAndDuplicates) {
  json document = Paper();
  document["system"]["graph"]["edges"].push_back({3, 3});
  ExpectParseError(document, "system.graph.edges[4]", "self-loop [3, 3]");

  document = Paper();
  document["system"]["graph"]["edges"].push_back({1, 2});
  ExpectParseError(document, "system.graph.edges[4]", "duplicate of edges[0] [1, 2]");

  document = Paper();
  document["system"]["graph"]["leader_to"] = {1, 1};
  ExpectParseError(document, "system.graph.leader_to[1]", "already listed");
}

TEST(ParseErrors, GraphEntriesMustBeIntegerPairs) {
  json document = Paper();
  document["system"]["graph"]["edges"][0] = {1.5, 2};
  ExpectParseError(document, "system.graph.edges[0][0]", "expected an integer follower number");

  document = Paper();
  document["system"]["graph"]["edges"][1] = {1, 2, 3};
  ExpectParseError(document, "system.graph.edges[1]", "expected a pair [j, i]");

  document = Paper();
  document["system"]["graph"]["leader_to"] = {"1"};
  ExpectParseError(document, "system.graph.leader_to[0]", "got string");
}

// Unreached followers are valid input: the spanning tree is the theory's job.
TEST(ParseErrors, UnreachedFollowerIsValidInput) {
  json document = Paper();
  document["system"]["graph"]["edges"] = {{1, 2}, {1, 3}};
  EXPECT_NO_THROW((void)ParseProblem(document));
}

TEST(ParseErrors, DesignFollowersArrayOfWrongLength) {
  json document = Paper();
  document["design"]["followers"] = json::array({json::object(), json::object(), json::object()});
  ExpectParseError(document, "design.followers", "expected 4 entries (one per follower), got 3");
}

TEST(ParseErrors, InitialEstimatesWrongSize) {
  json document = Paper();
  document["simulation"]["initial_estimates"] = json::array({json::object(), json::object()});
  ExpectParseError(document, "simulation.initial_estimates", "expected 4 entries");

  document = Paper();
  document["simulation"]["initial_estimates"] = {{"v_hat", {0, 0, 0}}};
  ExpectParseError(document, "simulation.initial_estimates.v_hat", "expected 2 entries, got 3");

  document = Paper();
  document["simulation"]["initial_estimates"] =
      json::array({json::object(), {{"X_hat", {{1, 0}}}}, json::object(), json::object()});
  ExpectParseError(document, "simulation.initial_estimates[1].X_hat", "expected 2x2, got 1x2");

  document = Paper();
  document["simulation"]["initial_estimates"] = {{"x_haat", {0, 0}}};
  ExpectParseError(document, "simulation.initial_estimates.x_haat", "did you mean x_hat");
}

// --- files ------------------------------------------------------------------

TEST(ReadJsonFile, MissingFile) {
  ExpectInputError([] { (void)ReadJsonFile("does/not/exist.json"); }, "",
                   "cannot open 'does/not/exist.json': No such file or directory");
}

TEST(ReadJsonFile, SyntaxErrorGivesLineAndColumn) {
  const TempFile file("{\n  \"system\": {\n    \"leader\": ,\n");
  const std::string message =
      ExpectInputError([&] { (void)ReadJsonFile(file.path()); }, "", "line 3, column 15");
  EXPECT_NE(message.find(file.path()), std::string::npos) << message;
  EXPECT_NE(message.find("unexpected ','"), std::string::npos) << message;
  EXPECT_EQ(message.find("json.exception"), std::string::npos) << message;
}

TEST(ReadJsonFile, NumberOverflowGivesLineAndColumn) {
  const TempFile file("{\n  \"x\": 1e999\n}\n");
  ExpectInputError([&] { (void)ReadJsonFile(file.path()); }, "", "line 2, column 8");
}

TEST(ReadJsonFile, EmptyFile) {
  const TempFile file("");
  ExpectInputError([&] { (void)ReadJsonFile(file.path()); }, "", "line 1, column 1");
}

TEST(ReadJsonFile, DuplicateKeyNamesItsPath) {
  // nlohmann keeps the last of two values silently; the file means one.
  TempFile file(R"({"system": {"leader": {"S": [[0]], "v0": [1], "S": [[1]]}}})");
  ExpectInputError([&] { (void)ReadJsonFile(file.path()); }, "system.leader.S", "duplicate key");
  // In an array: the index of the element (the second follower entry).
  const TempFile in_array(R"({"design": {"followers": [{"sigma": 1}, {"rho": 0, "sigma": 1,
      "sigma": 2}]}})",
                          "_array");
  ExpectInputError([&] { (void)ReadJsonFile(in_array.path()); }, "design.followers[1].sigma",
                   "duplicate key");
  // After nested arrays and objects, the index still counts elements.
  const TempFile nested(R"({"a": [[1, 2], {"x": [3]}, 4, {"y": 1, "y": 1}]})", "_nested");
  ExpectInputError([&] { (void)ReadJsonFile(nested.path()); }, "a[3].y", "duplicate key");
  const TempFile top(R"({"design": {}, "theory": {}, "design": {}})", "_top");
  ExpectInputError([&] { (void)ReadJsonFile(top.path()); }, "design", "duplicate key");
}

TEST(ReadJsonFile, SameKeyInDifferentObjectsIsFine) {
  const TempFile file(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 3}, {"x": 4}], "x": 5})");
  const json document = ReadJsonFile(file.path());
  EXPECT_EQ(document["c"][1]["x"], 4);
  EXPECT_EQ(document["x"], 5);
  // The bundled examples have no duplicates.
  EXPECT_NO_THROW((void)ReadJsonFile(ExamplePath("paper")));
  EXPECT_NO_THROW((void)ReadJsonFile(ExamplePath("heterogeneous")));
}

TEST(ReadJsonFile, DuplicateKeyWithControlCharactersIsOneLine) {
  const TempFile file("{\"a\\nb\\u001b[31m\": 1, \"a\\nb\\u001b[31m\": 2}");
  const std::string what =
      ExpectInputError([&] { (void)ReadJsonFile(file.path()); }, "a\\nb\\x1b[31m", "duplicate key");
  EXPECT_EQ(what.find('\x1b'), std::string::npos) << what;
}

// Nesting deeper than kMaxJsonDepth is refused while parsing, naming where
// the limit is crossed: a value 130 000 levels deep under a known key used to
// overflow the stack when the document was copied (issue 31, item 1).
TEST(ReadJsonFile, RefusesDeepNestingNamingThePath) {
  const std::size_t levels = 130000;
  const TempFile deep("{\"system\": {\"leader\": {\"S\": " + std::string(levels, '[') +
                      std::string(levels, ']') + "}}}");
  std::string limit_path = "system.leader.S";
  for (std::size_t k = 3; k < kMaxJsonDepth; ++k) limit_path += "[0]";
  ExpectInputError([&] { (void)ReadJsonFile(deep.path()); }, limit_path, "nested deeper than 256");
  // Objects count as well as arrays; the deepest accepted nesting reads.
  std::string objects;
  for (std::size_t k = 0; k <= kMaxJsonDepth; ++k) objects += "{\"a\": ";
  objects += "1" + std::string(kMaxJsonDepth + 1, '}');
  const TempFile deep_objects(objects, "_objects");
  std::string objects_path = "a";
  for (std::size_t k = 1; k < kMaxJsonDepth; ++k) objects_path += ".a";
  ExpectInputError([&] { (void)ReadJsonFile(deep_objects.path()); }, objects_path, "nested deeper");
  const TempFile at_limit(std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']'), "_at");
  const json read = ReadJsonFile(at_limit.path());
  EXPECT_TRUE(read.is_array());
}

// A `--set` value is bounded the same way.
TEST(ApplyOverride, RefusesDeepNesting) {
  json document = json::object();
  ExpectInputError(
      [&] {
        ApplyOverride(document, "sigma=" + std::string(100000, '[') + std::string(100000, ']'));
      },
      "--set", "nested deeper than 256");
  EXPECT_EQ(document, json::object());
}

// Non-regular files are refused before any read: a FIFO would block for
// ever (no writer), /dev/zero would be read until memory runs out.
TEST(ReadJsonFile, RefusesAFifo) {
  const std::string fifo =
      (std::filesystem::temp_directory_path() / ("petune_io_fifo_" + std::to_string(::getpid())))
          .string();
  std::remove(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ExpectInputError([&] { (void)ReadJsonFile(fifo); }, "", "a FIFO");
  std::remove(fifo.c_str());
}

TEST(ReadJsonFile, RefusesCharacterDevices) {
  ExpectInputError([] { (void)ReadJsonFile("/dev/zero"); }, "",
                   "cannot read '/dev/zero': a character device");
  ExpectInputError([] { (void)ReadJsonFile("/dev/null"); }, "", "a character device");
}

TEST(ReadJsonFile, RefusesADirectory) {
  ExpectInputError([] { (void)ReadJsonFile(std::filesystem::temp_directory_path().string()); }, "",
                   "Is a directory");
}

// A sparse file one byte over the cap is refused without being read; one of
// 101 MB (what `generate ring -N 100000` writes, refused by the old 64 MiB
// cap: issue 31, item 17) is read (and then fails as JSON: it is zeros).
TEST(ReadJsonFile, RefusesFilesOverTheSizeCap) {
  TempFile over("");
  std::filesystem::resize_file(over.path(), kMaxJsonFileBytes + 1);
  ExpectInputError([&] { (void)ReadJsonFile(over.path()); }, "", "larger than 1024 MiB");
  TempFile at("", "_at");
  std::filesystem::resize_file(at.path(), 101'000'000);
  const std::string what = ExpectInputError([&] { (void)ReadJsonFile(at.path()); }, "");
  EXPECT_EQ(what.find("larger than"), std::string::npos) << what;
}

// --- robustness: no input crashes the parser or leaks a nlohmann exception ---

void CollectPointers(const json& value, const json::json_pointer& here,
                     std::vector<json::json_pointer>& out) {
  out.push_back(here);
  if (value.is_object()) {
    for (const auto& item : value.items()) CollectPointers(item.value(), here / item.key(), out);
  } else if (value.is_array()) {
    for (std::size_t k = 0; k < value.size(); ++k) CollectPointers(value[k], here / k, out);
  }
}

TEST(Robustness, EveryNodeReplacedByEveryTypeGivesInputErrorOrParses) {
  for (const json& original : {Paper(), Heterogeneous()}) {
    std::vector<json::json_pointer> pointers;
    CollectPointers(original, json::json_pointer(), pointers);
    const json replacements[] = {nullptr,
                                 true,
                                 -1,
                                 0,
                                 1e308,
                                 "\xff",
                                 json::array(),
                                 json::object(),
                                 json::array({json::array()}),
                                 {{"x", 1}},
                                 {1, 2, 3},
                                 18446744073709551615u};
    for (const json::json_pointer& pointer : pointers) {
      for (const json& replacement : replacements) {
        json document = original;
        document[pointer] = replacement;
        try {
          (void)ParseProblem(document);
        } catch (const InputError& error) {
          EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos) << error.what();
        } catch (const std::exception& error) {
          ADD_FAILURE() << pointer.to_string() << " = "
                        << replacement.dump(-1, ' ', true, json::error_handler_t::replace) << ": "
                        << error.what();
        }
      }
    }
  }
}

}  // namespace
}  // namespace petune::io
