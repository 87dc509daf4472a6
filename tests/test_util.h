// Helpers shared by the tests: where the real recordings and the navfuse binary are, temp dirs.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace navfuse::testing {

// ../shared/datasets/<rel>; GTEST_SKIP in the caller when it is absent (see NAVFUSE_REQUIRE).
inline std::string SharedDataset(const std::string& rel) {
  return std::string(NAVFUSE_SHARED_DATASETS) + "/" + rel;
}
inline bool SharedDatasetsPresent() {
  return std::filesystem::is_directory(NAVFUSE_SHARED_DATASETS);
}
inline std::string SourcePath(const std::string& rel) {
  return std::string(NAVFUSE_SOURCE_DIR) + "/" + rel;
}
inline std::string NavfuseBinary() { return NAVFUSE_BINARY; }

// The bits of a double, to compare two doubles exactly (-0.0 and 0.0 differ).
inline uint64_t DoubleBits(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// A fresh empty directory under the system temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Runs a shell command, returns its exit status; stdout+stderr into *output if given.
int RunCommand(const std::string& command, std::string* output = nullptr);

// True when `tool` is on PATH.
bool HaveTool(const std::string& tool);
// The whole file (empty when it cannot be read).
std::string Slurp(const std::string& path);

// The figure ids of report.html (estimator/report.h).
inline const char* const kReportFigureIds[] = {
    "fig-mag-xy",   "fig-mag-time", "fig-heading", "fig-heading-error", "fig-heading-sources",
    "fig-velocity", "fig-lateral",  "fig-xc",      "fig-trajectory"};
// data-points of every <g class="series"> in text, in order.
std::vector<int> SvgDataPoints(const std::string& text);
// Opens html_path in headless Chromium (Debian's chromium) and puts the DOM the browser built
// into *dom. Returns chromium's exit status; its log goes to *log. work_dir holds its profile.
int DumpDomWithChromium(const std::string& html_path, const std::string& work_dir, std::string* dom,
                        std::string* log);
// Lays html_path out in headless Chromium in a window width_px wide and returns what the page
// measured of itself, as JSON: {"inner_width", "scroll_width", "too_wide": ["tag#id" of each
// element reaching past the window], "best_cells", "bottom": {"headline": px, "comparison": px,
// "figure-fig-heading-error": px, ...}} (bottom edges from the top of the page; -1 where the
// element is absent). A copy of the page with a measuring script added is what is opened.
std::string MeasureLayoutWithChromium(const std::string& html_path, const std::string& work_dir,
                                      int width_px, std::string* log);
// Checks, in a DOM from DumpDomWithChromium, that every figure (kReportFigureIds and `also`) is
// present with every series non-empty; "" when all are, else what is wrong.
std::string CheckReportFigures(const std::string& dom, const std::vector<std::string>& also = {});

}  // namespace navfuse::testing

// Skips the test (with a message) when ../shared/datasets is absent.
#define NAVFUSE_REQUIRE_DATASET(rel)                                                            \
  do {                                                                                          \
    if (!std::filesystem::exists(::navfuse::testing::SharedDataset(rel)))                       \
      GTEST_SKIP() << "real recording not present: " << ::navfuse::testing::SharedDataset(rel); \
  } while (0)
