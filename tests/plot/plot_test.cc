// The gnuplot plot module: the data file holds the exact values, the three images are what was
// asked for and byte-identical across runs and by-hand reruns, bad plots are refused.
#include "pipeline/plot/plot.h"

#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/image.h"
#include "pipeline/io/image_io.h"
#include "pipeline/plot/pdf.h"
#include "pipeline/plot/process.h"
#include "tests/support/temp_dir.h"

namespace semexp::plot {
namespace {

using semexp::testing::ReadText;
using semexp::testing::TempDir;

const double kNaN = std::nan("");

Plot TwoSeries() {
  Plot p;
  p.name = "two_series";
  p.title = "Coverage & <friends>";
  p.xlabel = "iteration";
  p.ylabel = "coverage [%]";
  p.width = 640;
  p.height = 400;
  Series a;
  a.title = "svoi_person";  // an underscore: must stay literal
  a.x = {0, 1, 2, 3, 4, 5};
  a.y = {0.1, 12.5, kNaN, 40.25, 60.125, 61};
  a.y_low = {0, 2, kNaN, 20, 40, kNaN};
  a.y_high = {10, 25, kNaN, 60, 80, 70};
  a.color = "#D55E00";
  Series b;
  b.title = "volumetric ≥ 0.7";
  b.x = {0, 2.5, 5};
  b.y = {-3e-7, 33.33333333, 90.5};
  b.dashed = true;
  p.series = {a, b};
  return p;
}

struct DatSeries {
  std::string title;
  std::vector<std::vector<double>> rows;
};

std::vector<DatSeries> ParseDat(const fs::path& path) {
  std::vector<DatSeries> series;
  std::istringstream in(ReadText(path));
  std::string line;
  int blank = 0;
  while (std::getline(in, line)) {
    if (line.empty()) {
      ++blank;
      continue;
    }
    if (line.rfind("# series: ", 0) == 0) {
      EXPECT_TRUE(series.empty() || blank == 2) << "blocks are separated by two blank lines";
      series.push_back({line.substr(10), {}});
    } else if (line[0] != '#') {
      EXPECT_FALSE(series.empty()) << line;
      EXPECT_EQ(blank, 0) << "no blank line inside a block";
      std::istringstream fields(line);
      std::vector<double> row;
      std::string field;
      while (fields >> field) row.push_back(field == "NaN" ? kNaN : std::stod(field));
      series.back().rows.push_back(row);
    }
    blank = 0;
  }
  return series;
}

void ExpectSame(double want, double got, const std::string& where) {
  if (std::isnan(want)) {
    EXPECT_TRUE(std::isnan(got)) << where;
  } else {
    EXPECT_EQ(want, got) << where;
  }
}

TEST(WritePlot, DataFileHoldsExactlyTheValues) {
  TempDir dir;
  const Plot p = TwoSeries();
  WritePlot(dir.path(), p);
  const std::vector<DatSeries> got = ParseDat(dir / "two_series.dat");
  ASSERT_EQ(got.size(), p.series.size());
  for (size_t i = 0; i < got.size(); ++i) {
    const Series& s = p.series[i];
    EXPECT_EQ(got[i].title, s.title);
    ASSERT_EQ(got[i].rows.size(), s.x.size());
    for (size_t k = 0; k < s.x.size(); ++k) {
      const std::vector<double>& row = got[i].rows[k];
      ASSERT_EQ(row.size(), s.y_low.empty() ? 2U : 4U);
      const std::string where = "series " + std::to_string(i) + " point " + std::to_string(k);
      ExpectSame(s.x[k], row[0], where);
      ExpectSame(s.y[k], row[1], where);
      if (row.size() == 4) {
        ExpectSame(s.y_low[k], row[2], where);
        ExpectSame(s.y_high[k], row[3], where);
      }
    }
  }
  for (const std::string& file : PlotFiles("two_series")) {
    EXPECT_TRUE(fs::is_regular_file(dir / file)) << file;
  }
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 5U) << "no scratch files left behind";
}

TEST(WritePlot, PngHasTheSizeAndShowsTheSeries) {
  TempDir dir;
  WritePlot(dir.path(), TwoSeries());
  const ImageU8 png = io::ReadPngRgb(dir / "two_series.png");
  EXPECT_EQ(png.width, 640);
  EXPECT_EQ(png.height, 400);
  size_t line = 0;    // #D55E00, antialiasing aside
  size_t band = 0;    // #D55E00 at 20 % on white: (247, 223, 204)
  size_t dashed = 0;  // the second series takes the palette's first colour
  ASSERT_EQ(SeriesColors(TwoSeries())[1], "#CC6677");
  for (size_t i = 0; i < png.data.size(); i += 3) {
    const int r = png.data[i];
    const int g = png.data[i + 1];
    const int b = png.data[i + 2];
    line += std::abs(r - 0xD5) < 12 && std::abs(g - 0x5E) < 12 && b < 12 ? 1 : 0;
    band += std::abs(r - 247) < 4 && std::abs(g - 223) < 4 && std::abs(b - 204) < 4 ? 1 : 0;
    dashed += std::abs(r - 0xCC) < 12 && std::abs(g - 0x66) < 12 && std::abs(b - 0x77) < 12 ? 1 : 0;
  }
  EXPECT_GT(line, 200U);
  EXPECT_GT(band, 2000U);
  EXPECT_GT(dashed, 100U);
}

TEST(WritePlot, SvgHoldsTitleAndLegend) {
  TempDir dir;
  WritePlot(dir.path(), TwoSeries());
  const std::string svg = ReadText(dir / "two_series.svg");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0U);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("width=\"640\" height=\"400\""), std::string::npos);
  EXPECT_EQ(svg.substr(svg.find_last_not_of("\n") - 5, 6), "</svg>");
  // XML-ish: every '<' opens a tag, a comment or a declaration (text escapes its own).
  for (size_t at = svg.find('<'); at != std::string::npos; at = svg.find('<', at + 1)) {
    const char next = svg[at + 1];
    ASSERT_TRUE(std::isalpha(static_cast<unsigned char>(next)) || next == '/' || next == '?' ||
                next == '!')
        << svg.substr(at, 40);
  }
  EXPECT_NE(svg.find("<text>Coverage &amp; &lt;friends></text>"), std::string::npos);
  EXPECT_NE(svg.find("<text>svoi_person</text>"), std::string::npos);
  EXPECT_NE(svg.find("<text>volumetric ≥ 0.7</text>"), std::string::npos);
  EXPECT_NE(svg.find("<text>iteration</text>"), std::string::npos);
}

TEST(WritePlot, PdfIsAPdfWithAFixedDate) {
  TempDir dir;
  WritePlot(dir.path(), TwoSeries());
  const std::string pdf = ReadText(dir / "two_series.pdf");
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0U);
  EXPECT_NE(pdf.find("/CreationDate (D:19700101000000"), std::string::npos);
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 460 288 ]"), std::string::npos);  // 6.4 x 4 in, whole points
  EXPECT_EQ(pdf.substr(pdf.find_last_not_of("\n") - 4, 5), "%%EOF");
  // The date was replaced in place: every xref offset still points at its object.
  const size_t startxref = pdf.rfind("startxref\n");
  ASSERT_NE(startxref, std::string::npos);
  const size_t xref = std::stoul(pdf.substr(startxref + 10));
  ASSERT_EQ(pdf.compare(xref, 5, "xref\n"), 0);
  std::istringstream table(pdf.substr(xref + 5));
  int first = 0;
  int count = 0;
  table >> first >> count;
  ASSERT_GT(count, 5);
  for (int i = 0; i < count; ++i) {
    size_t offset = 0;
    int generation = 0;
    std::string kind;
    table >> offset >> generation >> kind;
    if (kind != "n") continue;
    const std::string obj = std::to_string(first + i) + " 0 obj";
    EXPECT_EQ(pdf.compare(offset, obj.size(), obj), 0) << obj;
  }
}

TEST(WritePlot, TwoRunsGiveIdenticalBytes) {
  TempDir a;
  TempDir b;
  WritePlot(a.path(), TwoSeries());
  // Cairo stamps the PDF to the second: make sure the clock has moved.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  WritePlot(b.path(), TwoSeries());
  for (const std::string& file : PlotFiles("two_series")) {
    EXPECT_EQ(Sha256File(a / file), Sha256File(b / file)) << file;
  }
}

TEST(WritePlot, RerunningTheScriptByHandReproducesTheImages) {
  TempDir dir;
  WritePlot(dir.path(), TwoSeries());
  TempDir copy;
  for (const std::string& file : PlotFiles("two_series")) fs::copy(dir / file, copy / file);
  fs::remove(copy / "two_series.png");
  fs::remove(copy / "two_series.svg");
  const std::string cmd = "cd '" + copy.path().string() + "' && gnuplot two_series.gp";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(Sha256File(copy / "two_series.png"), Sha256File(dir / "two_series.png"));
  EXPECT_EQ(Sha256File(copy / "two_series.svg"), Sha256File(dir / "two_series.svg"));
  std::string pdf = ReadText(copy / "two_series.pdf");
  EXPECT_EQ(FixPdfDates(pdf), 1);
  EXPECT_EQ(pdf, ReadText(dir / "two_series.pdf"));  // all but the date
}

TEST(WritePlot, ScriptIsSelfContained) {
  TempDir dir;
  WritePlot(dir.path(), TwoSeries());
  const std::string gp = ReadText(dir / "two_series.gp");
  for (const char* want :
       {"set terminal pngcairo size 640,400 font 'DejaVu Sans,10' noenhanced",
        "set output 'two_series.png'", "set terminal svg size 640,400",
        "set output 'two_series.svg'", "set terminal pdfcairo size 6.4in,4in",
        "set output 'two_series.pdf'",
        "'two_series.dat' index 0 using 1:3:4 with filledcurves lc rgb '#D55E00' notitle",
        "'two_series.dat' index 1 using 1:2 with lines lw 2 dt 2 lc rgb '#CC6677' title "
        "'volumetric ≥ 0.7'",
        "set style fill transparent solid", "set grid", "set key bottom right"}) {
    EXPECT_NE(gp.find(want), std::string::npos) << want << "\n" << gp;
  }
  EXPECT_EQ(gp.find('"'), std::string::npos) << "single quotes only: no `command` substitution";
}

TEST(WritePlot, TitlesAreTakenLiterally) {
  TempDir dir;
  Plot p = TwoSeries();
  const fs::path marker = dir / "touched";
  p.title = "it's `touch " + marker.string() + "` \"q\" \\n @x";
  p.key = "off";
  WritePlot(dir.path(), p);
  EXPECT_FALSE(fs::exists(marker));
  EXPECT_NE(ReadText(dir / "two_series.svg")
                .find("<text>it's `touch " + marker.string() + "` \"q\" \\n @x</text>"),
            std::string::npos);
  EXPECT_EQ(ReadText(dir / "two_series.svg").find("<text>svoi_person</text>"), std::string::npos);
}

std::string CheckError(const Plot& p) {
  try {
    p.Check();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PlotCheck, RejectsBadPlots) {
  EXPECT_EQ(CheckError(TwoSeries()), "");
  Plot p = TwoSeries();
  p.series[0].y.pop_back();
  EXPECT_EQ(CheckError(p), "plot two_series: series[0].y: expected 6 values (as x), got 5");
  p = TwoSeries();
  p.series[0].y_high.clear();
  EXPECT_EQ(CheckError(p), "plot two_series: series[0].y_high: expected 6 values (as x), got 0");
  p = TwoSeries();
  p.series[1].color = "#12345g";
  EXPECT_EQ(CheckError(p), "plot two_series: series[1].color: expected #rrggbb, got '#12345g'");
  p.series[1].color = "red";
  EXPECT_NE(CheckError(p), "");
  p = TwoSeries();
  p.name = "bad name";
  EXPECT_EQ(CheckError(p), "plot bad name: name: expected [A-Za-z0-9_-]+, got 'bad name'");
  p.name = "";
  EXPECT_NE(CheckError(p), "");
  p.name = "../x";
  EXPECT_NE(CheckError(p), "");
  p = TwoSeries();
  p.key = "top left; system 'ls'";
  EXPECT_NE(CheckError(p).find("plot two_series: key: "), std::string::npos);
  p = TwoSeries();
  p.series[1].x = {0, 3, 2};
  EXPECT_EQ(CheckError(p), "plot two_series: series[1].x: expected ascending values");
  p = TwoSeries();
  p.series[1].y[0] = INFINITY;
  EXPECT_NE(CheckError(p), "");
  p = TwoSeries();
  p.series[1].x.clear();
  p.series[1].y.clear();
  EXPECT_EQ(CheckError(p), "plot two_series: series[1].x: no points");
  p = TwoSeries();
  p.ymin = 5;
  p.ymax = 5;
  EXPECT_NE(CheckError(p), "");
  p = TwoSeries();
  p.width = 8;
  EXPECT_NE(CheckError(p), "");
  p = TwoSeries();
  p.series.clear();
  EXPECT_EQ(CheckError(p), "plot two_series: series: no series");

  TempDir dir;
  p = TwoSeries();
  p.name = "bad/name";
  EXPECT_THROW(WritePlot(dir.path(), p), Error);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(PlotPalette, TenDistinctColoursThenCycles) {
  ASSERT_EQ(Palette().size(), 10U);
  Plot p;
  p.series.resize(12);
  p.series[1].color = "#000000";
  const std::vector<std::string> colors = SeriesColors(p);
  EXPECT_EQ(colors[0], Palette()[0]);
  EXPECT_EQ(colors[1], "#000000");
  EXPECT_EQ(colors[2], Palette()[1]);
  EXPECT_EQ(colors[11], Palette()[0]);
}

TEST(WritePlot, GnuplotFailureNamesTheScriptAndLeavesNothing) {
  TempDir dir;
  Plot p = TwoSeries();
  p.series.resize(1);
  p.series[0].y.assign(p.series[0].x.size(), kNaN);
  p.series[0].y_low.clear();
  p.series[0].y_high.clear();
  try {
    WritePlot(dir.path(), p);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    const std::string want = (dir / "two_series.gp").string() + ": gnuplot: failed (exit 1): ";
    EXPECT_EQ(std::string(e.what()).rfind(want, 0), 0U) << e.what();
    EXPECT_NE(std::string(e.what()).find("all points y value undefined"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(WritePlot, MissingGnuplotIsAnError) {
  TempDir dir;
  WritePlot(dir.path(), TwoSeries());  // finds the font while fc-list is on PATH
  const char* old_path = std::getenv("PATH");
  const std::string saved = old_path == nullptr ? "" : old_path;
  ::setenv("PATH", (dir / "empty").c_str(), 1);
  TempDir out;
  std::string what;
  try {
    WritePlot(out.path(), TwoSeries());
  } catch (const Error& e) {
    what = e.what();
  }
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(what.rfind((out / "two_series.gp").string() +
                           ": gnuplot: cannot run gnuplot (install gnuplot-nox): ",
                       0),
            0U)
      << what;
  EXPECT_TRUE(fs::is_empty(out.path()));
}

TEST(FixPdfDates, ReplacesDatesKeepingTheLength) {
  std::string pdf =
      "<< /Producer (cairo)\n   /CreationDate (D:20261213082715+01'00')\n"
      "   /ModDate (D:20261213082715Z)\n>>\nstartxref\n1234\n";
  const size_t size = pdf.size();
  EXPECT_EQ(FixPdfDates(pdf), 2);
  EXPECT_EQ(pdf.size(), size);
  EXPECT_NE(pdf.find("/CreationDate (D:19700101000000+00'00')"), std::string::npos) << pdf;
  EXPECT_NE(pdf.find("/ModDate (D:19700101000000Z)"), std::string::npos) << pdf;
  EXPECT_NE(pdf.find("startxref\n1234\n"), std::string::npos);
}

TEST(FirstErrorLine, PicksGnuplotsLocatedMessage) {
  EXPECT_EQ(FirstErrorLine("\nplot 'x.dat' using 1:2\n     ^\n\"x.gp\" line 3: all points y value "
                           "undefined!\n"),
            "\"x.gp\" line 3: all points y value undefined!");
  EXPECT_EQ(FirstErrorLine("\"x.gp\" line 3: warning: Cannot find or open file \"x.dat\"\n"
                           "\"x.gp\" line 3: No data in plot\n"),
            "\"x.gp\" line 3: No data in plot");
  EXPECT_EQ(FirstErrorLine("\nsomething odd\n"), "something odd");
}

}  // namespace
}  // namespace semexp::plot
