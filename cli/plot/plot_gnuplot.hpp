// Writing gnuplot scripts: the terminal, line styles and panel layout every
// figure shares, and number / string formatting. A script names its files
// relative to the figure directory (gnuplot runs there), so that a run
// directory moved with its figures can be redrawn.
#pragma once

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "plots.hpp"

namespace petune::cli::plots {

std::string Num(double value);    // full precision, e.g. "0.0123456789"
std::string Short(double value);  // short human form, e.g. "0.01", "4.58"

// `file` as a gnuplot string literal, relative to the figure directory.
std::string PathIn(const FigureContext& context, const std::filesystem::path& file);

const char* Extension(const FigureContext& context);

constexpr int kReferenceStyle = 101;  // leader reference / sampling period: black dashed
constexpr int kToleranceStyle = 102;  // tolerance: red dashed
constexpr int kMarkerStyle = 103;     // convergence time: grey dotted

// Vertical stack of panels sharing left/right margins (screen coordinates),
// the key in the right margin.
struct Layout {
  int width = 1000;
  int height = 600;
  int panels = 1;
  int top_px = 50;            // main title
  int bottom_px = 55;         // x tic labels and label of the bottom panel
  int gap_px = 75;            // x tic labels of a panel + title of the next one
  bool panel_titles = false;  // each panel has its own title (28 px more on top)
  double left = 0.09;
  double right = 0.80;
};

// The script of one time-series figure of a simulate directory.
class Script {
 public:
  Script(const FigureContext& context, const std::string& figure,
         const std::filesystem::path& source, const Layout& layout);

  std::ostream& out() { return os_; }

  // Margins of panel j (0 = top), its title, and the figure's title (drawn
  // once, as a label at the top of the canvas).
  void Panel(int j, const std::string& main_title, const std::string& panel_title = "");

  std::string Finish();

 private:
  Layout layout_;
  std::ostringstream os_;
};

// The head of a single-panel figure (tune, pareto): terminal, output,
// separator and grid, at width x height pixels.
std::string SimpleHead(const FigureContext& context, const std::string& figure,
                       const std::filesystem::path& source, int width, int height);

// `plot` over clauses joined with ", \\\n".
std::string PlotCommand(const std::vector<std::string>& clauses);

std::string Title(const std::string& text);  // "title '<text>'"

}  // namespace petune::cli::plots
