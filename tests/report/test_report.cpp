// report.html end to end (docs/report.md): written by simulate, tune and
// pareto --out and by `petune report DIR`, part of the run's output set, its
// embedded data equal to the run's own files (read here independently), and
// no hostile name can leave the text it is part of. The page in a browser:
// test_report_browser.py.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli/capture.hpp"
#include "petune/report/report.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kExample = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

json ReadJson(const fs::path& file) { return json::parse(ReadText(file)); }

// `text` single-quoted for /bin/sh.
std::string Quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

Output Petune(const std::string& arguments) {
  return Capture(std::string(PETUNE_EXE) + " " + arguments + " 2>&1");
}

// The page's data element, parsed.
json PageData(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"petune-data\">";
  const std::size_t begin = html.find(open);
  EXPECT_NE(begin, std::string::npos);
  const std::size_t end = html.find("</script>", begin);
  return json::parse(html.substr(begin + open.size(), end - begin - open.size()));
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class ReportCli : public ScratchDirectory {
 protected:
  ReportCli() : ScratchDirectory("petune_report") {}
};

TEST(ReportText, EscapingLeavesNoWayOut) {
  EXPECT_EQ(petune::report::EscapeHtml("<img src=x onerror=\"alert('1')\">&amp;"),
            "&lt;img src=x onerror=&quot;alert(&#39;1&#39;)&quot;&gt;&amp;amp;");
  const std::string hostile = json({{"name", "</script><!--<script>alert(1)</script>&"}}).dump();
  const std::string safe = petune::report::ScriptSafeJson(hostile);
  EXPECT_EQ(safe.find('<'), std::string::npos);
  EXPECT_EQ(safe.find('>'), std::string::npos);
  EXPECT_EQ(json::parse(safe), json::parse(hostile));  // the same data
  EXPECT_EQ(petune::report::ShellWord("runs/paper"), "runs/paper");
  EXPECT_EQ(petune::report::ShellWord("it's $HOME"), "'it'\\''s $HOME'");
  EXPECT_EQ(petune::report::ShellWord(""), "''");
}

// A directory named to break out of every context the page has (an element,
// an attribute, the data's script element, a shell command).
TEST_F(ReportCli, SimulateReportEscapesAHostileDirectoryAndHoldsTheRunsCounts) {
  const fs::path run = dir_ / "run <b id=\"x\">'&</script><script>alert(1)</script>";
  Output o = Petune("simulate " + kExample + " --out " + Quoted(run.string()));
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("report.html"), std::string::npos) << o.out;
  const std::string html = ReadText(run / "report.html");
  // The data element and the script: the name never closes one.
  EXPECT_EQ(Count(html, "</script>"), 2u);
  EXPECT_EQ(html.find("<b id="), std::string::npos);
  EXPECT_NE(html.find("run &lt;b id=&quot;x&quot;&gt;&#39;&amp;&lt;/script&gt;"),
            std::string::npos);
  // Offline: nothing on the page names an address to fetch.
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_NE(html.find("default-src 'none'"), std::string::npos);

  const json data = PageData(html);
  EXPECT_EQ(data.at("title"), "petune simulate: " + run.string());
  // The counts per follower are summary.json's, the raster's events
  // events.csv's rows.
  const json summary = ReadJson(run / "summary.json");
  EXPECT_EQ(data["simulate"]["counts"]["PETM-A"], summary["events"]["petm_a"]);
  EXPECT_EQ(data["simulate"]["counts"]["PETM-B"], summary["events"]["petm_b"]);
  std::size_t events = 0;
  for (const json& channel : data["simulate"]["sim"]["events"])
    for (const json& follower : channel) events += follower.size();
  std::ifstream csv(run / "events.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) rows += !line.empty();
  EXPECT_EQ(events, rows - 1);
  // 1501 samples downsampled to at most 400, from t = 0 to the end.
  const json& t = data["simulate"]["sim"]["t"];
  EXPECT_LE(t.size(), 400u);
  EXPECT_GE(t.size(), 350u);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_EQ(t.back(), summary["end_time"]);
  EXPECT_EQ(data["simulate"]["sim"]["e_norm"].size(), summary["events"]["petm_a"].size());
}

// The paper's Table 1, third row: thresholds below round-off near 13 s.
TEST_F(ReportCli, SimulateReportListsTheRunsRoundOffWarnings) {
  const fs::path run = dir_ / "table1";
  Output o =
      Petune("simulate " + kExample +
             " --set iota_S=0.5 --set iota_v=0.5 --set gamma_S=2.5 --set gamma_v=2.5 --out " +
             run.string());
  ASSERT_EQ(o.status, 0) << o.out;
  const json warnings = ReadJson(run / "summary.json")["warnings"];
  ASSERT_FALSE(warnings.empty());
  const std::string html = ReadText(run / "report.html");
  EXPECT_EQ(PageData(html)["warnings"], warnings);
  // Each in the page's static list, readable without the script.
  const std::string list =
      html.substr(html.find("<section id=\"warnings\">"),
                  html.find("</section>") - html.find("<section id=\"warnings\">"));
  EXPECT_EQ(Count(list, "<li>"), warnings.size());
  for (const json& w : warnings)
    EXPECT_NE(list.find(petune::report::EscapeHtml(w.get<std::string>())), std::string::npos) << w;
}

TEST_F(ReportCli, ParetoReportIsPartOfTheOutputSetAndHoldsTheFront) {
  const fs::path run = dir_ / "pareto";
  Output o = Petune("pareto " + kExample + " --spec " + std::string(PETUNE_SOURCE_DIR) +
                    "/examples/paper/pareto.json --budget 160 --threads 2 --out " + run.string());
  ASSERT_TRUE(o.status == 0 || o.status == 1) << o.out;
  EXPECT_NE(o.out.find("report: " + (run / "report.html").string()), std::string::npos) << o.out;
  const json manifest = ReadJson(run / "outputs.json");
  ASSERT_TRUE(manifest["files"].contains("report.html")) << manifest.dump();
  EXPECT_EQ(manifest["files"]["report.html"]["bytes"], fs::file_size(run / "report.html"));

  const json front = ReadJson(run / "front.json");
  const json data = PageData(ReadText(run / "report.html"));
  const json& points = data["pareto"]["points"];
  ASSERT_EQ(points.size(), front["points"].size());
  ASSERT_FALSE(points.empty());
  EXPECT_EQ(data["pareto"]["knee"], front["knee"]);
  EXPECT_EQ(data["pareto"]["reference"], front["reference"]);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const json& p = points[k];
    const json& f = front["points"][k];
    EXPECT_EQ(p["id"], f["id"]);
    EXPECT_EQ(p["objectives"], f["objectives"]);
    EXPECT_EQ(p["parameters"], f["parameters"]);
    EXPECT_EQ(p["export"], "petune export " + run.string() + " --pick " + f["id"].dump());
    for (int i = 1; i <= 4; ++i) {
      EXPECT_EQ(p["counts"]["PETM-A"][i - 1], f["metrics"]["events_a." + std::to_string(i)]);
      EXPECT_EQ(p["counts"]["PETM-B"][i - 1], f["metrics"]["events_b." + std::to_string(i)]);
      // The raster's triggers are the design's own: as many as front.json counts.
      EXPECT_EQ(p["sim"]["events"][0][i - 1].size(),
                f["metrics"]["events_a." + std::to_string(i)].get<double>());
    }
  }
  // The hypervolume curve is hypervolume.csv's.
  std::ifstream hv(run / "hypervolume.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(hv, line);) rows += !line.empty();
  EXPECT_EQ(data["pareto"]["hypervolume"].size(), rows - 1);

  // Every evaluation, for the view of all of them: evaluations.csv's.
  std::ifstream evaluations(run / "evaluations.csv");
  std::size_t ok = 0;
  rows = 0;
  for (std::string line; std::getline(evaluations, line);) {
    rows += !line.empty();
    ok += line.find(",ok,") != std::string::npos;
  }
  EXPECT_EQ(rows - 1, front["evaluations"].get<std::size_t>());
  EXPECT_EQ(data["pareto"]["evaluated"]["count"], front["evaluations"]);
  EXPECT_EQ(data["pareto"]["evaluated"]["ok"].size(), ok);

  // A page that is not the one the run wrote is caught like any other output.
  { std::ofstream(run / "report.html", std::ios::app) << " "; }
  o = Petune("export " + run.string() + " --pick knee -o " + (dir_ / "knee.json").string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("report.html is not the file the pareto run wrote"), std::string::npos)
      << o.out;
  // `petune report DIR` writes it again and records the set again.
  o = Petune("report " + run.string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("(pareto report, "), std::string::npos) << o.out;
  o = Petune("export " + run.string() + " --pick knee -o " + (dir_ / "knee.json").string());
  EXPECT_EQ(o.status, 0) << o.out;
  // The command line the run recorded, not `petune report`'s.
  const json again = PageData(ReadText(run / "report.html"));
  EXPECT_EQ(again["provenance"][0]["key"], "command line");
  EXPECT_NE(again["provenance"][0]["value"].get<std::string>().find(" pareto "), std::string::npos);
}

TEST_F(ReportCli, TuneReportHasTheHistoryAndBothDesigns) {
  const fs::path run = dir_ / "tune";
  Output o = Petune("tune " + kExample + " --spec " + std::string(PETUNE_SOURCE_DIR) +
                    "/examples/paper/tune.json --budget 40 --out " + run.string());
  ASSERT_TRUE(o.status == 0 || o.status == 1) << o.out;
  ASSERT_TRUE(ReadJson(run / "outputs.json")["files"].contains("report.html"));
  const json summary = ReadJson(run / "summary.json");
  const json data = PageData(ReadText(run / "report.html"));
  const json& t = data["tune"];
  std::ifstream csv(run / "history.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) rows += !line.empty();
  EXPECT_EQ(t["history"].size(), rows - 1);
  EXPECT_EQ(t["best_index"], summary["best_index"]);
  EXPECT_EQ(t["start"]["metrics"], summary["baseline_metrics"]);
  EXPECT_EQ(t["best"]["metrics"], summary["best_metrics"]);
  EXPECT_EQ(t["best"]["sim"]["messages"], summary["best_metrics"]["messages"]);
  EXPECT_EQ(t["start"]["sim"]["messages"], summary["baseline_metrics"]["messages"]);
  // The history's feasible best is the summary's best objective.
  double best = 1e300;
  for (const json& r : t["history"])
    if (r[2] == 1) best = std::min(best, r[1].get<double>());
  EXPECT_NEAR(best, summary["best_objective"].get<double>(),
              1e-7 * std::abs(summary["best_objective"].get<double>()));
}

TEST_F(ReportCli, ReportOfWhatIsNotARunDirectoryIsBadInput) {
  Output o = Petune("report " + dir_.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("not a petune output directory"), std::string::npos) << o.out;
  o = Petune("report " + (dir_ / "missing").string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("no such directory"), std::string::npos) << o.out;
}

}  // namespace
