#pragma once

// Line plots through gnuplot (docs/architecture.md): every figure is written as NAME.png, NAME.svg and
// NAME.pdf with its data (NAME.dat) and the gnuplot script (NAME.gp) beside it, so a user can
// restyle it and rerun `gnuplot NAME.gp`. Outputs are byte-identical for identical inputs.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace semexp::plot {

// One curve. x and y have equal length; y_low/y_high are empty or of the same length and draw a
// shaded band (e.g. a 95 % interval over seeds) under the curve.
struct Series {
  std::string title;           // legend entry
  std::vector<double> x;       // abscissae, ascending
  std::vector<double> y;       // ordinates; NaN = gap
  std::vector<double> y_low;   // band lower edge (optional)
  std::vector<double> y_high;  // band upper edge (optional)
  std::string color;           // "#rrggbb"; empty = the palette's next colour
  bool dashed = false;         // dashed line (e.g. a compat variant beside the paper's)
};

struct Plot {
  std::string name;    // file stem: NAME.{png,svg,pdf,dat,gp}; [A-Za-z0-9_-]+
  std::string title;   // figure title; empty = none
  std::string xlabel;  // x axis label
  std::string ylabel;  // y axis label
  std::vector<Series> series;
  std::optional<double> ymin;  // y range; unset = autoscale
  std::optional<double> ymax;
  bool log_y = false;                // logarithmic y axis; values <= 0 are not drawn
  std::string key = "bottom right";  // gnuplot `set key` position, or "off"
  int width = 800;                   // PNG size in pixels (SVG the same; PDF at 100 px/inch)
  int height = 500;

  // Throws Error("plot NAME", field, ...) for an empty name, mismatched lengths, bad colours.
  void Check() const;
};

// Writes dir/NAME.{dat,gp} and runs gnuplot on the script to produce dir/NAME.{png,svg,pdf}.
// Throws Error naming the file when gnuplot is missing or fails (its stderr's first line).
void WritePlot(const std::filesystem::path& dir, const Plot& plot);

// The five file names WritePlot produces for a plot named `name`, in a fixed order
// (png, svg, pdf, dat, gp).
std::vector<std::string> PlotFiles(const std::string& name);

// The fixed series palette: ten colours after Paul Tol's colour-blind-safe "muted" scheme (nine)
// and a dark grey, "#rrggbb"; series without a colour take them in order, cycling.
const std::vector<std::string>& Palette();

// The colour every series of `plot` is drawn in (its own, or the palette's next).
std::vector<std::string> SeriesColors(const Plot& plot);

}  // namespace semexp::plot
