#include "pipeline/plot/script.h"

#include <array>
#include <cmath>
#include <cstdio>

namespace semexp::plot {
namespace {

constexpr int kFontSize = 10;       // PNG/SVG points (= pixels: cairo draws PNGs at 72 dpi)
constexpr double kPdfScale = 0.72;  // pt per px at the PDF's 100 px/inch
constexpr double kBandOpacity = 0.2;
constexpr int kLineWidth = 2;

// A gnuplot single-quoted string: taken literally (no backslash escapes, no `command`
// substitution, which double quotes would perform); a quote is written twice.
std::string Quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) {
    if (c == '\'') {
      q += "''";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      q += ' ';  // a line break would end the command
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::string OneLine(const std::string& text) {
  std::string line = text;
  for (char& c : line) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  return line;
}

std::string Fixed(double v) {
  std::array<char, 32> s{};
  std::snprintf(s.data(), s.size(), "%g", v);
  return s.data();
}

std::string Range(const std::optional<double>& lo, const std::optional<double>& hi) {
  // Built piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  std::string range = "[";
  range += lo ? Number(*lo) : "*";
  range += ":";
  range += hi ? Number(*hi) : "*";
  return range + "]";
}

// The terminals, each followed by the plot (the first one) or `replot`.
std::string Terminals(const Plot& plot, const std::string& font, const std::string& plot_command) {
  const std::string size = std::to_string(plot.width) + "," + std::to_string(plot.height);
  const std::string fonts = Quote(font + "," + std::to_string(kFontSize));
  std::string s;
  s += "# PNG, width x height pixels.\n";
  s += "set terminal pngcairo size " + size + " font " + fonts + " noenhanced\n";
  s += "set output '" + plot.name + ".png'\n";
  s += plot_command;
  s += "\n# SVG, the same size in px.\n";
  s += "set terminal svg size " + size + " font " + fonts + " noenhanced background '#ffffff'\n";
  s += "set output '" + plot.name + ".svg'\n";
  s += "replot\n";
  s += "\n# PDF at 100 px per inch; fonts and lines scaled to look as in the PNG.\n";
  s += "set terminal pdfcairo size " + Fixed(plot.width / 100.0) + "in," +
       Fixed(plot.height / 100.0) + "in font " + Quote(font + "," + Fixed(kFontSize * kPdfScale)) +
       " linewidth " + Fixed(2 * kPdfScale) + " noenhanced\n";
  s += "set output '" + plot.name + ".pdf'\n";
  s += "replot\n";
  s += "unset output\n";
  return s;
}

}  // namespace

std::string Number(double v) {
  if (std::isnan(v)) return "NaN";
  std::array<char, 32> s{};
  std::snprintf(s.data(), s.size(), "%.10g", v);
  return s.data();
}

std::string DataText(const Plot& plot) {
  std::string s = "# " + plot.name + ".dat: the data of " + plot.name +
                  ".gp. One block per series (gnuplot index 0, 1, ...),\n"
                  "# columns x y [low high]; NaN = no value.\n";
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const Series& series = plot.series[i];
    if (i > 0) s += "\n\n";
    s += "# series: " + OneLine(series.title) + "\n";
    const bool band = !series.y_low.empty();
    for (size_t k = 0; k < series.x.size(); ++k) {
      s += Number(series.x[k]) + " " + Number(series.y[k]);
      if (band) {
        s += " ";
        s += Number(series.y_low[k]);
        s += " ";
        s += Number(series.y_high[k]);
      }
      s += "\n";
    }
  }
  return s;
}

std::string ScriptText(const Plot& plot, const std::string& font) {
  const std::string dat = "'" + plot.name + ".dat'";
  std::string s = "# " + plot.name + ".gp: written by semexp. Draws " + plot.name + ".dat into " +
                  plot.name + ".png, .svg and .pdf;\n# rerun it in this " +
                  "directory after editing: gnuplot " + plot.name + ".gp\n";
  s += "reset\n";
  s += "set encoding utf8\n";
  s += "set decimalsign '.'\n";
  s += "# Titles and labels are taken literally (noenhanced terminals: no _ subscripts).\n";
  if (!plot.title.empty()) s += "set title " + Quote(plot.title) + "\n";
  s += "set xlabel " + Quote(plot.xlabel) + "\n";
  s += "set ylabel " + Quote(plot.ylabel) + "\n";
  s += "set autoscale xfix\n";
  s += "set yrange ";
  s += Range(plot.ymin, plot.ymax) + "\n";
  if (plot.log_y) s += "set logscale y\n";
  s += "set grid\n";
  s += plot.key == "off" ? "unset key\n" : "set key " + plot.key + "\n";
  s += "set style fill transparent solid " + Fixed(kBandOpacity) + " noborder\n";
  s += "# NaN in the data is an undefined point: a gap in the line or band.\n";

  // Bands first, so that no band covers another series' line.
  const std::vector<std::string> colors = SeriesColors(plot);
  std::vector<std::string> parts;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    if (plot.series[i].y_low.empty()) continue;
    parts.push_back(dat + " index " + std::to_string(i) +
                    " using 1:3:4 with filledcurves lc rgb '" + colors[i] + "' notitle");
  }
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const Series& series = plot.series[i];
    parts.push_back(dat + " index " + std::to_string(i) + " using 1:2 with lines lw " +
                    std::to_string(kLineWidth) + " dt " + (series.dashed ? "2" : "1") +
                    " lc rgb '" + colors[i] + "' title " + Quote(series.title));
  }
  std::string command = "plot";
  for (size_t i = 0; i < parts.size(); ++i) {
    command += (i == 0 ? " " : ", \\\n     ") + parts[i];
  }
  command += "\n";
  s += "\n";
  s += Terminals(plot, font, command);
  return s;
}

}  // namespace semexp::plot
