#include "petune/io/result_files.hpp"

#include <algorithm>
#include <filesystem>
#include <tuple>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/io/internal/files.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::io {

// Every output is written atomically (files.hpp: built in memory at full
// precision, then renamed): a killed run never leaves a truncated CSV for
// `petune plot` to read.

void WriteTrajectoriesCsv(const std::string& file, const Problem& problem,
                          const SimulationResult& result) {
  if (!result.has_trajectories) throw Error("no trajectories were recorded");
  const Trajectories& tr = result.trajectories;
  WriteFileAtomically(file, [&](std::ostream& out) {
    out << "t";
    for (Eigen::Index k = 0; k < tr.v.rows(); ++k) out << ",v_" << k + 1;
    const int N = problem.system.N();
    for (int i = 0; i < N; ++i) {
      const int f = i + 1;
      for (Eigen::Index k = 0; k < tr.r[i].rows(); ++k) out << ",r" << f << "_" << k + 1;
      for (Eigen::Index k = 0; k < tr.y[i].rows(); ++k) out << ",y" << f << "_" << k + 1;
      for (Eigen::Index k = 0; k < tr.e[i].rows(); ++k) out << ",e" << f << "_" << k + 1;
      for (Eigen::Index k = 0; k < tr.u[i].rows(); ++k) out << ",u" << f << "_" << k + 1;
      out << ",e" << f << "_norm";
    }
    out << "\n";
    for (size_t s = 0; s < tr.t.size(); ++s) {
      const Eigen::Index c = static_cast<Eigen::Index>(s);
      out << tr.t[s];
      for (Eigen::Index k = 0; k < tr.v.rows(); ++k) out << "," << tr.v(k, c);
      for (int i = 0; i < N; ++i) {
        for (const Eigen::MatrixXd* m : {&tr.r[i], &tr.y[i], &tr.e[i], &tr.u[i]}) {
          for (Eigen::Index k = 0; k < m->rows(); ++k) out << "," << (*m)(k, c);
        }
        out << "," << tr.e_norm[i](c);
      }
      out << "\n";
    }
  });
}

void WriteEventsCsv(const std::string& file, const SimulationResult& result) {
  std::vector<std::tuple<double, int, int>> rows;  // t, channel, follower
  for (int ch = 0; ch < kChannelCount; ++ch) {
    const ChannelEvents& ev = result.events[ch];
    for (size_t i = 0; i < ev.times.size(); ++i) {
      for (double t : ev.times[i]) rows.emplace_back(t, ch, static_cast<int>(i) + 1);
    }
  }
  std::sort(rows.begin(), rows.end());
  WriteFileAtomically(file, [&](std::ostream& out) {
    out << "channel,follower,t\n";
    for (const auto& [t, ch, follower] : rows)
      out << ChannelName(static_cast<Channel>(ch)) << "," << follower << "," << t << "\n";
  });
}

void WriteSimulationDirectory(const std::string& dir, const Problem& problem,
                              const SimulationResult& result) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create directory '" + dir + "': " + ec.message());
  const std::filesystem::path base(dir);
  WriteTrajectoriesCsv((base / "trajectories.csv").string(), problem, result);
  WriteEventsCsv((base / "events.csv").string(), result);
  for (const auto& [name, document] : {std::pair{"summary.json", ResultToJson(problem, result)},
                                       std::pair{"problem.json", ProblemToJson(problem)}}) {
    WriteFileAtomically((base / name).string(), document.dump(2) + "\n");
  }
}

}  // namespace petune::io
