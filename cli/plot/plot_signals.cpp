// The signal figures of a simulate directory: outputs and inputs against
// time (one panel per component) and the regulation errors.
#include <algorithm>
#include <cmath>

#include "plot_gnuplot.hpp"
#include "plot_simulation.hpp"

namespace petune::cli::plots {

namespace {

void DeclareData(Script& s, const FigureContext& context, const std::filesystem::path& file) {
  s.out() << "data = " << PathIn(context, file) << "\n";
  s.out() << "set datafile columnheaders\n";
}

std::string Clause(int column, const std::string& style) {
  return "data using 1:" + std::to_string(column + 1) + " with lines " + style;
}

std::string ConvergenceText(const SimulationData& d) {
  const std::string tol = Short(d.tolerance);
  if (d.convergence_time) {
    return "max_i |e_i| < " + tol + " from t_c = " + Short(*d.convergence_time) + " s on";
  }
  return "max_i |e_i| did not stay below " + tol + " before the horizon";
}

}  // namespace

std::string SignalFigure(const SimulationData& d, const FigureContext& context,
                         const std::string& figure, std::vector<int> FollowerColumns::*signal,
                         const std::string& title, const std::string& ylabel, bool reference) {
  const int K = Components(d, signal);
  Layout layout;
  layout.panels = K;
  layout.height = K == 1 ? 600 : 150 + 330 * K;
  layout.panel_titles = K > 1;
  Script s(context, figure, d.dir, layout);
  DeclareData(s, context, d.dir / "trajectories.csv");
  s.out() << "set xrange [0:" << Num(d.t_end) << "]\n";
  s.out() << "set ylabel " << GnuplotString(ylabel) << "\n";
  s.out() << "set xzeroaxis lt -1 lw 0.8\n";
  for (int k = 0; k < K; ++k) {
    s.Panel(k, title, K > 1 ? "component " + std::to_string(k + 1) : "");
    s.out() << (k == K - 1 ? "set xlabel 't [s]'\n" : "unset xlabel\n");
    std::vector<std::string> clauses;
    for (int i = 0; i < N(d); ++i) {
      const std::vector<int>& columns = d.followers[i].*signal;
      if (k >= static_cast<int>(columns.size())) continue;
      clauses.push_back(Clause(columns[k], "lt " + std::to_string(i + 1) + " " +
                                               Title("follower " + std::to_string(i + 1))));
    }
    if (reference) {
      // One leader reference when every follower tracks the same -F_i v.
      std::vector<int> refs;
      for (const FollowerColumns& f : d.followers) {
        if (k < static_cast<int>(f.r.size())) refs.push_back(f.r[k]);
      }
      const bool shared = std::all_of(refs.begin(), refs.end(),
                                      [&](int c) { return SameColumn(d, refs.front(), c); });
      if (shared && !refs.empty()) {
        clauses.push_back(Clause(refs.front(), "lt " + std::to_string(kReferenceStyle) + " " +
                                                   Title("leader reference")));
      } else {
        for (int i = 0; i < N(d); ++i) {
          if (k >= static_cast<int>(d.followers[i].r.size())) continue;
          clauses.push_back(
              Clause(d.followers[i].r[k], "lt " + std::to_string(i + 1) + " dt (8,6) lw 1 " +
                                              Title("reference r_" + std::to_string(i + 1))));
        }
      }
    }
    s.out() << PlotCommand(clauses);
  }
  return s.Finish();
}

std::string ErrorsFigure(const SimulationData& d, const FigureContext& context) {
  // One linear panel per output component (so that the key names only the
  // follower and fits the margin), each with the ±tolerance band, then |e_i|.
  const int K = Components(d, &FollowerColumns::e);
  Layout layout;
  layout.panels = K + 1;
  layout.height = K == 1 ? 800 : 120 + 300 * (K + 1);
  layout.panel_titles = true;
  Script s(context, "errors", d.dir, layout);
  DeclareData(s, context, d.dir / "trajectories.csv");
  const std::string title = "Regulation errors e_i  (" + ConvergenceText(d) + ")";
  const bool tolerance = std::isfinite(d.tolerance);
  s.out() << "set xrange [0:" << Num(d.t_end) << "]\n";
  if (tolerance) s.out() << "tol = " << Num(d.tolerance) << "\n";
  if (d.convergence_time) {
    s.out() << "tc = " << Num(*d.convergence_time) << "\n";
    s.out() << "set arrow 1 from tc, graph 0 to tc, graph 1 nohead lt " << kMarkerStyle
            << " front\n";
    s.out() << "set label 2 " << GnuplotString("t_c = " + Short(*d.convergence_time) + " s")
            << " at tc, graph 0.92 offset 0.6,0 left front\n";
  }

  for (int k = 0; k < K; ++k) {
    s.Panel(k, title,
            K == 1 ? "e_i (linear scale)"
                   : "e_i, output component " + std::to_string(k + 1) + " (linear scale)");
    s.out() << "unset xlabel\nset ylabel "
            << GnuplotString(K == 1 ? "e_i" : "e_{i," + std::to_string(k + 1) + "}")
            << "\nset xzeroaxis lt -1 lw 0.8\n";
    std::vector<std::string> clauses;
    for (int i = 0; i < N(d); ++i) {
      const std::vector<int>& e = d.followers[i].e;
      if (k >= static_cast<int>(e.size())) continue;
      clauses.push_back(Clause(
          e[k], "lt " + std::to_string(i + 1) + " " + Title("follower " + std::to_string(i + 1))));
    }
    if (tolerance) {
      clauses.push_back("tol with lines lt " + std::to_string(kToleranceStyle) + " " +
                        Title("±tolerance " + Short(d.tolerance)));
      clauses.push_back("-tol with lines lt " + std::to_string(kToleranceStyle) + " notitle");
    }
    s.out() << PlotCommand(clauses);
  }

  // |e_i|, log scale; bounded below so zero crossings don't stretch the
  // axis over many decades.
  double max_norm = 0.0;
  for (const FollowerColumns& f : d.followers) {
    for (size_t row = 0; row < d.trajectories.rows.size(); ++row) {
      const double value = Number(d.trajectories, row, f.e_norm);
      if (std::isfinite(value)) max_norm = std::max(max_norm, value);
    }
  }
  s.Panel(K, title, "|e_i| (log scale)");
  s.out() << "set xlabel 't [s]'\nset ylabel '|e_i|'\n"
          << "unset xzeroaxis\nset logscale y\nset format y '10^{%L}'\n";
  if (max_norm > 0.0) {
    const double low = std::min(max_norm * 1e-6, tolerance ? d.tolerance / 100.0 : max_norm * 1e-6);
    s.out() << "set yrange [" << Num(low) << ":" << Num(max_norm * 3.0) << "]\n";
  }
  std::vector<std::string> clauses;
  for (int i = 0; i < N(d); ++i) {
    clauses.push_back(
        Clause(d.followers[i].e_norm,
               "lt " + std::to_string(i + 1) + " " + Title("follower " + std::to_string(i + 1))));
  }
  if (tolerance) {
    clauses.push_back("tol with lines lt " + std::to_string(kToleranceStyle) + " " +
                      Title("tolerance " + Short(d.tolerance)));
  }
  s.out() << PlotCommand(clauses);
  return s.Finish();
}

}  // namespace petune::cli::plots
