#include "tests/test_util.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

namespace navfuse::testing {

TempDir::TempDir() {
  std::random_device rd;
  for (int i = 0; i < 100; ++i) {
    auto p = std::filesystem::temp_directory_path() /
             ("navfuse_test_" + std::to_string(rd()) + std::to_string(i));
    if (std::filesystem::create_directory(p)) {
      path_ = p;
      return;
    }
  }
  ADD_FAILURE() << "cannot create a temporary directory";
}

TempDir::~TempDir() {
  std::error_code ec;
  if (!path_.empty()) std::filesystem::remove_all(path_, ec);
}

int RunCommand(const std::string& command, std::string* output) {
  std::string cmd = command + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) {
    if (output) output->append(buf.data(), n);
  }
  int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool HaveTool(const std::string& tool) {
  return RunCommand("command -v " + tool + " >/dev/null") == 0;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<int> SvgDataPoints(const std::string& text) {
  std::vector<int> out;
  const std::string tag = "class=\"series\"", attr = "data-points=\"";
  for (size_t at = text.find(tag); at != std::string::npos; at = text.find(tag, at + 1)) {
    const size_t close = text.find('>', at), a = text.find(attr, at);
    if (a == std::string::npos || a > close) continue;
    out.push_back(std::atoi(text.c_str() + a + attr.size()));
  }
  return out;
}

int DumpDomWithChromium(const std::string& html_path, const std::string& work_dir, std::string* dom,
                        std::string* log) {
  const std::string dom_path = work_dir + "/dom.html", log_path = work_dir + "/chromium.log";
  const std::string cmd =
      "(timeout 30 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--disable-dev-shm-usage --user-data-dir=" +
      work_dir + "/profile --dump-dom file://" + html_path + " > " + dom_path + " 2> " + log_path +
      ")";
  const int rc = RunCommand(cmd);
  *dom = Slurp(dom_path);
  if (log) *log = Slurp(log_path);
  return rc;
}

std::string MeasureLayoutWithChromium(const std::string& html_path, const std::string& work_dir,
                                      int width_px, std::string* log) {
  static const char* kProbe = R"js(<script>
(function () {
  const w = window.innerWidth, out = {inner_width: w, too_wide: [], bottom: {},
    best_cells: document.querySelectorAll("td.best").length};
  for (const id of ["headline", "comparison", "figure-fig-heading", "figure-fig-heading-error"]) {
    const e = document.getElementById(id);
    out.bottom[id] = e ? e.getBoundingClientRect().bottom + window.scrollY : -1;
  }
  for (const d of document.querySelectorAll("details")) d.open = true;
  out.scroll_width = document.documentElement.scrollWidth;
  for (const e of document.querySelectorAll("body *")) {
    if (e.closest("svg") && e.tagName.toLowerCase() != "svg") continue;  // clipped to its plot
    const r = e.getBoundingClientRect();
    const overflows = e.scrollWidth > e.clientWidth + 1 && getComputedStyle(e).overflowX != "visible";
    if ((r.width > 0 && r.right > w + 0.5) || overflows)
      out.too_wide.push(e.tagName.toLowerCase() + (e.id ? "#" + e.id : ""));
  }
  const p = document.createElement("pre");
  p.id = "layout-probe";
  p.textContent = JSON.stringify(out);
  document.body.appendChild(p);
})();
</script>)js";
  std::string html = Slurp(html_path);
  const size_t end = html.rfind("</body>");
  if (end == std::string::npos) return "";
  html.insert(end, kProbe);
  const std::string probe_path = work_dir + "/probed.html", dom_path = work_dir + "/probed.dom";
  std::ofstream(probe_path) << html;
  const std::string cmd =
      "(timeout 30 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--disable-dev-shm-usage --window-size=" +
      std::to_string(width_px) + ",1500 --user-data-dir=" + work_dir +
      "/profile --dump-dom file://" + probe_path + " > " + dom_path + " 2> " + work_dir +
      "/probe.log)";
  RunCommand(cmd);
  if (log) *log = Slurp(work_dir + "/probe.log");
  const std::string dom = Slurp(dom_path);
  const size_t at = dom.find("<pre id=\"layout-probe\">");
  if (at == std::string::npos) return "";
  const size_t from = dom.find('>', at) + 1, to = dom.find("</pre>", from);
  std::string json = dom.substr(from, to - from);
  for (const auto& [esc, ch] : {std::pair<std::string, std::string>{"&quot;", "\""},
                                {"&lt;", "<"},
                                {"&gt;", ">"},
                                {"&amp;", "&"}}) {
    for (size_t k = json.find(esc); k != std::string::npos; k = json.find(esc, k + ch.size()))
      json.replace(k, esc.size(), ch);
  }
  return json;
}

std::string CheckReportFigures(const std::string& dom, const std::vector<std::string>& also) {
  if (dom.find("</html>") == std::string::npos) return "no complete page: " + dom.substr(0, 300);
  std::vector<std::string> ids(std::begin(kReportFigureIds), std::end(kReportFigureIds));
  ids.insert(ids.end(), also.begin(), also.end());
  for (const std::string& id : ids) {
    const size_t at = dom.find(std::string("<svg id=\"") + id + "\"");
    if (at == std::string::npos) return id + " missing from the rendered DOM";
    const size_t end = dom.find("</svg>", at);
    if (end == std::string::npos) return id + " not closed";
    const auto points = SvgDataPoints(dom.substr(at, end - at));
    if (points.empty()) return id + " has no series";
    for (int n : points)
      if (n <= 0) return id + " has an empty series";
  }
  return "";
}

}  // namespace navfuse::testing
