// The event figures of a simulate directory: the trigger instants of every
// channel and follower, and the inter-event times against the periods.
#include <algorithm>
#include <iomanip>
#include <limits>
#include <sstream>

#include "plot_gnuplot.hpp"
#include "plot_simulation.hpp"

namespace petune::cli::plots {

namespace {

// Whether the channel samples at the network's T (else at each follower's
// Ts_i): the channel table's.
bool AtT(int channel) { return Channels()[channel].sampled_at_T; }

// One panel's data file, read with its header.
void PanelFile(Script& s, const FigureContext& context, int channel) {
  s.out() << "file = " << PathIn(context, context.fig_dir / ChannelFile(channel)) << "\n";
  s.out() << "set datafile columnheaders\n";
}

size_t Count(const SimulationData& d, int channel) {
  size_t total = 0;
  for (const auto& times : d.events[channel]) total += times.size();
  return total;
}

// "T = 0.01 s" / "T_s = 0.01 s" (or a range) for a channel's period.
std::string PeriodText(const SimulationData& d, int channel) {
  if (AtT(channel)) return d.sampling.T ? "T = " + Short(*d.sampling.T) + " s" : "";
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto& ts : d.sampling.Ts) {
    if (!ts) continue;
    low = std::min(low, *ts);
    high = std::max(high, *ts);
  }
  if (!(low <= high)) return "";
  if (low == high) return "T_s = " + Short(low) + " s";
  return "T_{s,i} = " + Short(low) + "…" + Short(high) + " s";
}

std::string ChannelTitle(const SimulationData& d, int channel) {
  std::string title = ChannelLabel(channel) + ": " + std::string(Channels()[channel].role) + ", " +
                      std::to_string(Count(d, channel)) + " triggers";
  const std::string period = PeriodText(d, channel);
  if (!period.empty()) title += ", checked every " + period;
  return title;
}

}  // namespace

std::vector<int> ChannelsWithEvents(const SimulationData& d) {
  std::vector<int> channels;
  for (int ch = 0; ch < kChannelCount; ++ch) {
    for (const auto& times : d.events[ch]) {
      if (!times.empty()) {
        channels.push_back(ch);
        break;
      }
    }
  }
  return channels;
}

std::string EventsFigure(const SimulationData& d, const FigureContext& context) {
  const std::vector<int> channels = ChannelsWithEvents(d);
  Layout layout;
  layout.panels = std::max<int>(1, static_cast<int>(channels.size()));
  layout.left = 0.15;
  layout.right = 0.96;
  layout.panel_titles = true;
  const int panel_px = std::max(150, 28 * N(d) + 60);
  layout.height = layout.top_px + layout.bottom_px + layout.panels * panel_px +
                  (layout.panels - 1) * layout.gap_px;
  Script s(context, "events", d.dir, layout);
  const std::string title = "Trigger instants per channel and follower (t > 0)";
  s.out() << "set xrange [0:" << Num(d.t_end) << "]\n";
  s.out() << "set yrange [" << N(d) + 0.6 << ":0.4]\nunset key\nset grid noytics\n";
  s.out() << "set ytics (";
  for (int i = 0; i < N(d); ++i) {
    s.out() << (i > 0 ? ", " : "") << GnuplotString("follower " + std::to_string(i + 1)) << " "
            << i + 1;
  }
  s.out() << ")\n";
  if (channels.empty()) {
    s.Panel(0, title);
    s.out() << "set xlabel 't [s]'\nset label 3 'no triggers recorded on any channel' at graph "
               "0.5, graph 0.5 center\n"
            << "plot 1/0 notitle\n";
    return s.Finish();
  }
  for (size_t j = 0; j < channels.size(); ++j) {
    const int ch = channels[j];
    s.Panel(static_cast<int>(j), title, ChannelTitle(d, ch));
    s.out() << (j + 1 == channels.size() ? "set xlabel 't [s]'\n" : "unset xlabel\n");
    PanelFile(s, context, ch);
    std::vector<std::string> clauses;
    for (int i = 0; i < N(d); ++i) {
      if (d.events[ch][i].empty()) continue;
      const std::string f = std::to_string(i + 1);
      clauses.push_back("file using 2:($1==" + f + " ? " + f +
                        "-0.36 : 1/0):(0):(0.72) with "
                        "vectors nohead lt " +
                        f + " lw 1.2 notitle");
    }
    s.out() << PlotCommand(clauses);
  }
  return s.Finish();
}

std::string InterEventFigure(const SimulationData& d, const FigureContext& context) {
  const std::vector<int> channels = ChannelsWithEvents(d);
  Layout layout;
  layout.panels = std::max<int>(1, static_cast<int>(channels.size()));
  layout.height = layout.panels == 1 ? 600 : 120 + 300 * layout.panels;
  layout.panel_titles = true;
  Script s(context, "inter_event", d.dir, layout);
  const std::string title =
      "Inter-event times per channel and follower (plotted at the later trigger)";
  s.out() << "set xrange [0:" << Num(d.t_end) << "]\n";
  s.out() << "set logscale y\nset ylabel 'inter-event time [s]'\n";
  if (channels.empty()) {
    s.Panel(0, title);
    s.out() << "unset logscale y\nset xlabel 't [s]'\n"
            << "set label 3 'no triggers recorded on any channel' at graph 0.5, graph 0.5 center\n"
            << "plot 1/0 notitle\n";
    return s.Finish();
  }
  for (size_t j = 0; j < channels.size(); ++j) {
    const int ch = channels[j];
    // y range: a bit below the smallest of period and intervals, above the largest.
    double low = std::numeric_limits<double>::infinity(), high = 0.0;
    for (int i = 0; i < N(d); ++i) {
      double previous = 0.0;
      for (double t : d.events[ch][i]) {
        if (t - previous > 0.0) {
          low = std::min(low, t - previous);
          high = std::max(high, t - previous);
        }
        previous = t;
      }
      const std::optional<double>& period = AtT(ch) ? d.sampling.T : d.sampling.Ts[i];
      if (period && *period > 0.0) {
        low = std::min(low, *period);
        high = std::max(high, *period);
      }
    }
    s.Panel(static_cast<int>(j), title, ChannelTitle(d, ch));
    s.out() << (j + 1 == channels.size() ? "set xlabel 't [s]'\n" : "unset xlabel\n");
    if (low <= high && low > 0.0) {
      s.out() << "set yrange [" << Num(low / 1.6) << ":" << Num(high * 1.6) << "]\n";
    }
    PanelFile(s, context, ch);
    std::vector<std::string> clauses;
    for (int i = 0; i < N(d); ++i) {
      if (d.events[ch][i].empty()) continue;
      const std::string f = std::to_string(i + 1);
      clauses.push_back("file using 2:($1==" + f + " ? $3 : 1/0) with points lt " + f + " " +
                        Title("follower " + f));
    }
    // Reference: the channel's sampling period (the smallest possible interval).
    int tag = 10;  // labels 10.. name the periods when they differ per follower
    if (AtT(ch)) {
      if (d.sampling.T) {
        clauses.push_back(Num(*d.sampling.T) + " with lines lt " + std::to_string(kReferenceStyle) +
                          " " + Title("T = " + Short(*d.sampling.T) + " s"));
      }
    } else {
      std::vector<double> distinct;
      for (const auto& ts : d.sampling.Ts) {
        if (ts && std::find(distinct.begin(), distinct.end(), *ts) == distinct.end()) {
          distinct.push_back(*ts);
        }
      }
      // One line per distinct period; when they differ, each line is labelled
      // in the plot with its value and followers (the key has no room).
      for (double ts : distinct) {
        if (distinct.size() == 1) {
          clauses.push_back(Num(ts) + " with lines lt " + std::to_string(kReferenceStyle) + " " +
                            Title("T_s = " + Short(ts) + " s"));
          break;
        }
        std::string who;
        for (int i = 0; i < N(d); ++i) {
          if (d.sampling.Ts[i] == ts) who += (who.empty() ? "" : ", ") + std::to_string(i + 1);
        }
        s.out() << "set label " << tag++ << " "
                << GnuplotString("T_s = " + Short(ts) + " s (follower" +
                                 (who.find(',') == std::string::npos ? " " : "s ") + who + ")")
                << " at graph 0.99, first " << Num(ts) << " right offset 0,0.7 front\n";
        clauses.push_back(Num(ts) + " with lines lt " + std::to_string(kReferenceStyle) + " " +
                          (tag == 11 ? Title("T_{s,i} (periods)") : "notitle"));
      }
    }
    s.out() << PlotCommand(clauses);
    for (int t = 10; t < tag; ++t) s.out() << "unset label " << t << "\n";
  }
  return s.Finish();
}

// events_petm_<x>.csv: follower, t, inter_event (time since the previous
// trigger of the same follower on that channel; the first interval counts
// from t = 0, where every channel transmits).
std::string ChannelEventsCsv(const SimulationData& d, int channel) {
  std::ostringstream os;
  os << std::setprecision(17);
  os << "follower,t,inter_event\n";
  for (int i = 0; i < N(d); ++i) {
    double previous = 0.0;
    for (double t : d.events[channel][i]) {
      os << i + 1 << "," << t << "," << t - previous << "\n";
      previous = t;
    }
  }
  return os.str();
}

}  // namespace petune::cli::plots
