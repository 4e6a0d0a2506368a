// petune reproduce [--json]: the paper's Tables 1, 2, 3 and 5 side by side
// with petune's numbers, and the direction of every trend the paper states.
#include <cmath>
#include <functional>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "common.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::cli {

namespace {

using nlohmann::json;

struct Row {
  std::string label;
  std::vector<double> paper;
  std::vector<double> petune;
};

struct Table {
  std::string id, title, note;
  std::vector<std::string> columns;
  std::vector<Row> rows;
};

struct Trend {
  std::string statement;
  bool holds = false;
};

SimulationResult Run(const std::function<void(Problem&)>& change, Problem* used = nullptr) {
  Problem p = PaperExampleProblem();
  change(p);
  if (used != nullptr) *used = p;
  return Simulator(p).Simulate(RunOptions{false, false});
}

std::vector<double> ToDoubles(const std::vector<int>& v) { return {v.begin(), v.end()}; }

bool Increasing(const std::vector<double>& v) {
  for (size_t k = 1; k < v.size(); ++k) {
    if (!(v[k] > v[k - 1])) return false;
  }
  return true;
}

struct Reproduction {
  std::vector<Table> tables;
  std::vector<Trend> trends;
};

Reproduction Reproduce() {
  Reproduction out;

  // Table 1: PETM-A per transmitting pair; pair j-i counts j's broadcasts.
  {
    Table t{"table1",
            "Table 1: PETM-A triggers under different iota_S = iota_v, gamma_S = gamma_v",
            "pair j-i counts follower j's broadcasts; follower 4 sends to nobody",
            {"1-2", "1-3", "2-4", "3-4"},
            {}};
    const double iota[3] = {2, 1, 0.5}, gamma[3] = {1, 2, 2.5};
    const std::vector<std::vector<double>> paper = {
        {18, 18, 26, 25}, {30, 30, 37, 37}, {79, 79, 120, 94}};
    for (int k = 0; k < 3; ++k) {
      const SimulationResult r = Run([&](Problem& p) {
        for (auto& f : p.design.followers) {
          f.iota_S = f.iota_v = iota[k];
          f.gamma_S = f.gamma_v = gamma[k];
        }
      });
      const std::vector<int>& a = r.channel(Channel::kA).counts;
      std::ostringstream label;
      label << "iota = " << iota[k] << ", gamma = " << gamma[k];
      t.rows.push_back(
          {label.str(), paper[k], {double(a[0]), double(a[0]), double(a[1]), double(a[2])}});
    }
    bool holds = true;
    for (int c = 0; c < 4; ++c) {
      holds = holds && Increasing({t.rows[0].petune[c], t.rows[1].petune[c], t.rows[2].petune[c]});
    }
    out.trends.push_back(
        {"Table 1: smaller iota / larger gamma -> more PETM-A triggers (every pair)", holds});
    out.tables.push_back(t);
  }

  // Table 2: PETM-B per agent under (iota_psi, gamma_psi).
  {
    Table t{"table2",
            "Table 2: PETM-B triggers under different iota_psi, gamma_psi",
            "",
            {"1", "2", "3", "4"},
            {}};
    const double iota[3] = {3, 2, 0.5}, gamma[3] = {0.5, 1, 1};
    const std::vector<std::vector<double>> paper = {
        {14, 14, 10, 11}, {27, 26, 20, 24}, {32, 39, 41, 60}};
    for (int k = 0; k < 3; ++k) {
      const SimulationResult r = Run([&](Problem& p) {
        for (auto& f : p.design.followers) {
          f.iota_psi = iota[k];
          f.gamma_psi = gamma[k];
        }
      });
      std::ostringstream label;
      label << "iota_psi = " << iota[k] << ", gamma_psi = " << gamma[k];
      t.rows.push_back({label.str(), paper[k], ToDoubles(r.channel(Channel::kB).counts)});
    }
    bool holds = true;
    for (int c = 0; c < 4; ++c) {
      holds = holds && Increasing({t.rows[0].petune[c], t.rows[1].petune[c], t.rows[2].petune[c]});
    }
    out.trends.push_back(
        {"Table 2: smaller iota_psi / larger gamma_psi -> more PETM-B triggers (every agent)",
         holds});
    out.tables.push_back(t);
  }

  // Fig. 1-2-2: larger iota and smaller gamma converge more slowly.
  {
    const SimulationResult blue = Run([](Problem& p) {
      for (auto& f : p.design.followers) {
        f.iota_S = f.iota_v = 2, f.gamma_S = f.gamma_v = 1, f.iota_psi = 3, f.gamma_psi = 0.5;
      }
    });
    const SimulationResult red = Run([](Problem& p) {
      for (auto& f : p.design.followers) {
        f.iota_S = f.iota_v = 0.5, f.gamma_S = f.gamma_v = 2.5, f.iota_psi = 0.5, f.gamma_psi = 1;
      }
    });
    std::ostringstream s;
    s << std::setprecision(3) << "Fig. 5: larger iota / smaller gamma converge more slowly ("
      << blue.convergence_time << " s vs " << red.convergence_time << " s)";
    out.trends.push_back({s.str(), blue.convergence_time > red.convergence_time});
  }

  // Fig. 4: larger mu converges faster, with diminishing returns. The paper
  // judges by eye; IAE measures the whole transient (the 0.02-crossing time
  // alone is dominated by the last slow oscillation).
  {
    double conv[3], iae[3];
    for (int k = 0; k < 3; ++k) {
      const SimulationResult r = Run([&](Problem& p) { p.design.mu1 = p.design.mu2 = k + 1.0; });
      conv[k] = r.convergence_time;
      iae[k] = r.iae;
    }
    std::ostringstream s;
    s << std::setprecision(3) << "Fig. 4: mu = 1 -> 2 -> 3 converges faster, 2 -> 3 only "
      << "slightly (IAE " << iae[0] << ", " << iae[1] << ", " << iae[2] << "; convergence time "
      << conv[0] << ", " << conv[1] << ", " << conv[2] << " s)";
    out.trends.push_back({s.str(), iae[0] > iae[1] && iae[1] > iae[2] &&
                                       iae[0] - iae[1] > iae[1] - iae[2] && conv[0] > conv[1] &&
                                       conv[1] > conv[2]});
  }

  // Table 3: PETM-B under sigma = rho.
  {
    Table t{"table3",
            "Table 3: PETM-B triggers under different sigma_i = rho_i",
            "the paper gives one number per column (total or one agent, unstated); petune "
            "shows agents 1..4 and their mean. The paper's 34 at sigma = rho = 1 also differs "
            "from its own Table 2 (27 26 20 24) for the same design",
            {"paper", "#1", "#2", "#3", "#4", "mean"},
            {}};
    const double values[6] = {0, 0.8, 0.9, 1.0, 1.1, 1.2};
    const double paper[6] = {971, 845, 769, 34, 765, 843};
    std::vector<double> means;
    for (int k = 0; k < 6; ++k) {
      const SimulationResult r = Run([&](Problem& p) {
        for (auto& f : p.design.followers) f.sigma = f.rho = values[k];
      });
      std::vector<double> row = ToDoubles(r.channel(Channel::kB).counts);
      const double mean = (row[0] + row[1] + row[2] + row[3]) / 4.0;
      row.insert(row.begin(), paper[k]);
      row.push_back(mean);
      means.push_back(mean);
      std::ostringstream label;
      label << "sigma = rho = " << values[k];
      t.rows.push_back({label.str(), {}, row});
    }
    out.trends.push_back(
        {"Table 3: PETM-B triggers fall from sigma = rho = 0 to 1 and rise again to 1.2",
         means[0] > means[1] && means[1] > means[2] && means[2] > means[3] && means[3] < means[4] &&
             means[4] < means[5]});
    out.tables.push_back(t);
  }

  // Table 5: PETM-C on, iota_psi_bar = iota_omega_bar.
  {
    Table t{"table5",
            "Table 5: PETM-C on (iota_omega = 2, gamma_omega = 1) under iota_psi_bar = "
            "iota_omega_bar",
            "paper: error, PETM-B, PETM-C (one number each); petune: final error (max_i |e_i| "
            "over the last 2 s) and the mean trigger count per agent",
            {"paper err", "err", "paper B", "B/agent", "paper C", "C/agent"},
            {}};
    const double bars[4] = {0, 0.001, 0.01, 0.02};
    const double paper_err[4] = {0.0008, 0.0013, 0.0070, 0.0132};
    const double paper_b[4] = {286, 17, 13, 12};
    const double paper_c[4] = {1015, 984, 597, 366};
    std::vector<double> err, b, c;
    for (int k = 0; k < 4; ++k) {
      const SimulationResult r = Run([&](Problem& p) {
        p.design.petm_c = true;
        for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = bars[k];
      });
      err.push_back(r.final_error);
      b.push_back(r.channel(Channel::kB).total() / 4.0);
      c.push_back(r.channel(Channel::kC).total() / 4.0);
      std::ostringstream label;
      label << "bar = " << bars[k];
      t.rows.push_back({label.str(),
                        {},
                        {paper_err[k], err.back(), paper_b[k], b.back(), paper_c[k], c.back()}});
    }
    out.trends.push_back({"Table 5: larger iota_bar -> larger regulation error", Increasing(err)});
    out.trends.push_back(
        {"Table 5: larger iota_bar -> fewer PETM-B and PETM-C triggers",
         Increasing({-b[0], -b[1], -b[2], -b[3]}) && Increasing({-c[0], -c[1], -c[2], -c[3]})});
    out.tables.push_back(t);
  }
  return out;
}

std::string Cell(double v) {
  std::ostringstream os;
  if (v == static_cast<long>(v) && std::abs(v) < 1e7) {
    os << static_cast<long>(v);
  } else if (std::abs(v) >= 10) {
    os << std::fixed << std::setprecision(1) << v;
  } else {
    os << std::setprecision(3) << v;
  }
  return os.str();
}

void Print(std::ostream& os, const Reproduction& r) {
  for (const Table& t : r.tables) {
    os << t.title << "\n";
    if (!t.note.empty()) os << "  (" << t.note << ")\n";
    const bool paired = !t.rows.empty() && !t.rows[0].paper.empty();
    os << "  " << std::left << std::setw(30) << "" << std::right;
    if (paired) {
      os << std::setw(22) << "paper"
         << "   " << std::setw(22) << "petune";
    } else {
      for (const auto& c : t.columns) os << std::setw(10) << c;
    }
    os << "\n";
    if (paired) {
      os << "  " << std::left << std::setw(30) << "" << std::right;
      for (int side = 0; side < 2; ++side) {
        for (const auto& c : t.columns) os << std::setw(5) << c;
        os << (side == 0 ? "   " : "");
        for (size_t k = t.columns.size() * 5; k < 22; ++k) os << ' ';
      }
      os << "\n";
    }
    for (const Row& row : t.rows) {
      os << "  " << std::left << std::setw(30) << row.label << std::right;
      if (paired) {
        for (double v : row.paper) os << std::setw(5) << Cell(v);
        for (size_t k = row.paper.size() * 5; k < 22; ++k) os << ' ';
        os << "   ";
        for (double v : row.petune) os << std::setw(5) << Cell(v);
      } else {
        for (double v : row.petune) os << std::setw(10) << Cell(v);
      }
      os << "\n";
    }
    os << "\n";
  }
  os << "Trends the paper states:\n";
  for (const Trend& t : r.trends)
    os << "  [" << (t.holds ? "holds" : "FAILS") << "] " << t.statement << "\n";
}

json ToJson(const Reproduction& r) {
  json out;
  for (const Table& t : r.tables) {
    json rows = json::array();
    for (const Row& row : t.rows) {
      rows.push_back({{"label", row.label}, {"paper", row.paper}, {"petune", row.petune}});
    }
    out["tables"][t.id] = {
        {"title", t.title}, {"columns", t.columns}, {"rows", rows}, {"note", t.note}};
  }
  out["trends"] = json::array();
  for (const Trend& t : r.trends) {
    out["trends"].push_back({{"statement", t.statement}, {"holds", t.holds}});
  }
  return out;
}

}  // namespace

void RegisterReproduceCommand(CLI::App& app, int* exit_code) {
  auto json_output = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Reproduce the paper's Tables 1, 2, 3 and 5 on its example (docs/design.md §1), side by side "
      "with the paper's numbers, and check every trend the paper states. Exit 1 if a trend fails.");
  cmd->add_flag("--json", *json_output, "Print one JSON object instead of the tables");
  cmd->callback([json_output, exit_code] {
    *exit_code = RunGuarded([&] {
      const Reproduction r = Reproduce();
      if (*json_output) {
        std::cout << ToJson(r).dump(2) << "\n";
      } else {
        Print(std::cout, r);
      }
      for (const Trend& t : r.trends) {
        if (!t.holds) return kExitFailed;
      }
      return kExitOk;
    });
  });
}

}  // namespace petune::cli
