#include "pipeline/plot/plot.h"

#include <cmath>
#include <cstddef>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/plot/pdf.h"
#include "pipeline/plot/process.h"
#include "pipeline/plot/script.h"

namespace semexp::plot {
namespace {

// Fonts the script may name, in order of preference. Naming one that exists keeps fontconfig
// from silently substituting whatever its default is.
constexpr const char* kFonts[] = {"DejaVu Sans", "Liberation Sans", "FreeSans", "Noto Sans"};

bool ValidName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

bool ValidColor(const std::string& color) {
  if (color.size() != 7 || color[0] != '#') return false;
  for (size_t i = 1; i < 7; ++i) {
    const char c = color[i];
    const bool hex = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
    if (!hex) return false;
  }
  return true;
}

// `set key` takes the text unquoted: words and numbers only.
bool ValidKey(const std::string& key) {
  if (key.empty()) return false;
  for (char c : key) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == ' ' || c == '.' ||
                    c == ',' || c == '-' || c == '+';
    if (!ok) return false;
  }
  return true;
}

// An edge of a band: finite, or NaN for none.
bool ValidEdge(double v) { return std::isnan(v) || std::isfinite(v); }

void CheckSeries(const std::string& file, const Series& s, size_t index) {
  const std::string field = "series[" + std::to_string(index) + "]";
  Require(!s.x.empty(), file, field + ".x", "no points");
  Require(s.y.size() == s.x.size(), file, field + ".y",
          "expected " + std::to_string(s.x.size()) + " values (as x), got " +
              std::to_string(s.y.size()));
  for (size_t k = 0; k < s.x.size(); ++k) {
    Require(std::isfinite(s.x[k]), file, field + ".x", "expected finite values");
    Require(k == 0 || s.x[k] >= s.x[k - 1], file, field + ".x", "expected ascending values");
    Require(ValidEdge(s.y[k]), file, field + ".y", "expected finite values or NaN");
  }
  const bool band = !s.y_low.empty() || !s.y_high.empty();
  if (band) {
    for (const auto& [edge, values] : {std::pair{".y_low", &s.y_low}, {".y_high", &s.y_high}}) {
      Require(values->size() == s.x.size(), file, field + edge,
              "expected " + std::to_string(s.x.size()) + " values (as x), got " +
                  std::to_string(values->size()));
      for (double v : *values) {
        Require(ValidEdge(v), file, field + edge, "expected finite values or NaN");
      }
    }
  }
  Require(s.color.empty() || ValidColor(s.color), file, field + ".color",
          "expected #rrggbb, got '" + s.color + "'");
}

// The first font of kFonts that fontconfig knows; throws Error naming `file` if none.
const std::string& PlotFont(const std::string& file, const fs::path& cwd) {
  static const std::string font = [&] {
    std::string tried;
    for (const char* candidate : kFonts) {
      const ProcessResult r = RunProcess({"fc-list", "-q", candidate}, cwd);
      if (!r.started) {
        throw Error(file, "font",
                    "cannot run fc-list to find a font (install fontconfig): " + r.error);
      }
      if (r.exit_code == 0) return std::string(candidate);
      tried += (tried.empty() ? "" : ", ") + std::string(candidate);
    }
    throw Error(file, "font", "none of " + tried + " is installed (install fonts-dejavu-core)");
  }();
  return font;
}

// A scratch directory beside the outputs, removed unless released: gnuplot writes there, so a
// failed run leaves no partial file in `dir`.
class WorkDir {
 public:
  WorkDir(const fs::path& dir, const std::string& name) : path_(StagingName(dir / name)) {
    std::error_code ec;
    fs::remove_all(path_, ec);
    fs::create_directory(path_, ec);
    if (ec) throw Error(path_.string(), "", "cannot create directory: " + ec.message());
  }
  ~WorkDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void RunGnuplot(const fs::path& work, const Plot& plot, const fs::path& script_path) {
  // TZ and SOURCE_DATE_EPOCH make a cairo that honours the latter write the same date FixPdfDates
  // writes; C.UTF-8 keeps gnuplot's messages and number parsing independent of the user's locale.
  const ProcessResult r =
      RunProcess({"gnuplot", plot.name + ".gp"}, work,
                 {{"TZ", "UTC"}, {"SOURCE_DATE_EPOCH", "0"}, {"LC_ALL", "C.UTF-8"}});
  const std::string file = script_path.string();
  if (!r.started) {
    throw Error(file, "gnuplot", "cannot run gnuplot (install gnuplot-nox): " + r.error);
  }
  if (r.exit_code != 0) {
    const std::string why = r.exit_code < 0 ? r.error : "exit " + std::to_string(r.exit_code);
    throw Error(file, "gnuplot", "failed (" + why + "): " + FirstErrorLine(r.err));
  }
  for (const char* ext : {".png", ".svg", ".pdf"}) {
    const fs::path out = work / (plot.name + ext);
    Require(fs::is_regular_file(out) && fs::file_size(out) > 0, file, "gnuplot",
            "wrote no " + plot.name + ext + ": " + FirstErrorLine(r.err));
  }
}

}  // namespace

void Plot::Check() const {
  const std::string file = "plot " + name;
  Require(ValidName(name), file, "name", "expected [A-Za-z0-9_-]+, got '" + name + "'");
  Require(!series.empty(), file, "series", "no series");
  for (size_t i = 0; i < series.size(); ++i) CheckSeries(file, series[i], i);
  Require(!ymin || std::isfinite(*ymin), file, "ymin", "expected a finite value");
  Require(!ymax || std::isfinite(*ymax), file, "ymax", "expected a finite value");
  Require(!ymin || !ymax || *ymin < *ymax, file, "ymax", "expected ymax > ymin");
  Require(!log_y || !ymin || *ymin > 0, file, "ymin", "expected a value > 0 (log_y)");
  Require(!log_y || !ymax || *ymax > 0, file, "ymax", "expected a value > 0 (log_y)");
  Require(ValidKey(key), file, "key",
          "expected 'off' or a gnuplot key position such as 'bottom right', got '" + key + "'");
  Require(width >= 16 && width <= 8192, file, "width", "expected 16..8192");
  Require(height >= 16 && height <= 8192, file, "height", "expected 16..8192");
}

const std::vector<std::string>& Palette() {
  // Tol's muted order (rose, indigo, sand, green, cyan, wine, teal, olive, purple), then grey.
  static const std::vector<std::string> palette = {"#CC6677", "#332288", "#DDCC77", "#117733",
                                                   "#88CCEE", "#882255", "#44AA99", "#999933",
                                                   "#AA4499", "#555555"};
  return palette;
}

std::vector<std::string> SeriesColors(const Plot& plot) {
  std::vector<std::string> colors;
  size_t next = 0;
  for (const Series& s : plot.series) {
    colors.push_back(s.color.empty() ? Palette()[next++ % Palette().size()] : s.color);
  }
  return colors;
}

std::vector<std::string> PlotFiles(const std::string& name) {
  return {name + ".png", name + ".svg", name + ".pdf", name + ".dat", name + ".gp"};
}

void WritePlot(const fs::path& dir, const Plot& plot) {
  plot.Check();
  EnsureWritableDir(dir);
  const std::string& font = PlotFont("plot " + plot.name, dir);
  WorkDir work(dir, plot.name);
  WriteFileAtomic(work.path() / (plot.name + ".dat"), DataText(plot));
  WriteFileAtomic(work.path() / (plot.name + ".gp"), ScriptText(plot, font));
  RunGnuplot(work.path(), plot, dir / (plot.name + ".gp"));

  const fs::path pdf_path = work.path() / (plot.name + ".pdf");
  std::string pdf = ReadFile(pdf_path);
  FixPdfDates(pdf);
  WriteFileAtomic(pdf_path, pdf);
  // Each rename replaces one file atomically; the set is complete once the last lands.
  for (const std::string& file : PlotFiles(plot.name)) {
    std::error_code ec;
    fs::rename(work.path() / file, dir / file, ec);
    if (ec) throw Error((dir / file).string(), "", "cannot publish: " + ec.message());
  }
}

}  // namespace semexp::plot
