#include "pipeline/report/viewer_page.h"

#include "pipeline/report/html.h"

namespace semexp::report {
namespace {

constexpr const char* kStyle = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 1em; color: #222; }
#controls { display: flex; flex-wrap: wrap; gap: 1em; align-items: center; margin-bottom: .5em; }
#panels { display: flex; gap: 8px; width: 100%; }
.panel canvas { border: 1px solid #ddd; display: block; }
#legend { display: flex; flex-wrap: wrap; gap: .3em 1em; margin: .5em 0; font-size: .9em; }
.entry { display: inline-flex; align-items: center; gap: .3em; }
.swatch { display: inline-block; width: 1em; height: 1em; border: 1px solid #999; }
#history table { border-collapse: collapse; font-size: .85em; margin-top: .5em; }
#history th, #history td { border-bottom: 1px solid #ddd; padding: .15em .6em; text-align: right; }
#history tr.flip td { background: #fde2e1; }
.status { color: #666; font-size: .85em; }
)";

}  // namespace

std::string ViewerIndex(const std::string& title, const std::vector<ViewerRun>& runs) {
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>";
  h += HtmlEscape(title);
  h += " — map viewer</title>\n<style>";
  h += kStyle;
  h += "</style>\n<script src=\"three.min.js\"></script>\n<script src=\"OrbitControls.js\"></script>\n"
       "<script src=\"viewer.js\"></script>\n</head>\n<body>\n<h1>";
  h += HtmlEscape(title);
  h += " — map viewer</h1>\n<p><a href=\"../index.html\">back to the report</a>. Drag to turn, "
       "scroll to zoom, right-drag to pan; click a voxel for its label history. The slider shows "
       "the map after each iteration.</p>\n<div id=\"controls\">\n"
       "<label>run <select id=\"left-run\"></select></label>\n"
       "<label>beside it <select id=\"right-run\"></select></label>\n"
       "<label>colour by <select id=\"mode\"><option value=\"class\">class</option>"
       "<option value=\"confidence\">confidence</option><option value=\"visits\">visits</option>"
       "<option value=\"correctness\">correctness</option></select></label>\n"
       "<label>iteration <input type=\"range\" id=\"iteration\" min=\"0\" max=\"0\" value=\"0\">"
       " <span id=\"iteration-value\"></span></label>\n"
       "<span>voxels drawn: <span id=\"drawn-count\"></span></span>\n"
       "<span class=\"status\" id=\"status\">loading</span>\n"
       "<span class=\"status\">first frame: <span id=\"load-ms\"></span></span>\n</div>\n"
       "<div id=\"legend\"></div>\n<div id=\"panels\"></div>\n<div id=\"history\"></div>\n";
  for (const ViewerRun& r : runs) {
    h += "<span hidden data-history=\"" + HtmlEscape(r.id) + "\" data-src=\"" +
         HtmlEscape(r.history) + "\" data-label=\"" + HtmlEscape(r.label) + "\"></span>\n";
    h += "<script>semexpViewer.expect(\"" + HtmlEscape(r.id) + "\");</script>\n<script src=\"" +
         HtmlEscape(r.map) + "\"></script>\n";
  }
  h += "<script>semexpViewer.start();</script>\n</body>\n</html>\n";
  return h;
}

}  // namespace semexp::report
