#pragma once

// The text of NAME.dat and NAME.gp (internal to semexp_plot).

#include <string>

#include "pipeline/plot/plot.h"

namespace semexp::plot {

// %.10g, or "NaN".
std::string Number(double v);

// NAME.dat: a `# series: TITLE` comment and one `x y [low high]` line per point for every series,
// series separated by two blank lines (gnuplot `index` blocks, in series order).
std::string DataText(const Plot& plot);

// NAME.gp: draws NAME.dat into NAME.png (pngcairo), NAME.svg (svg) and NAME.pdf (pdfcairo) when
// run in its directory; `font` is a fontconfig family that exists.
std::string ScriptText(const Plot& plot, const std::string& font);

}  // namespace semexp::plot
