#include "estimator/outputs/report.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "estimator/common/numeric.h"
#include "estimator/outputs/svg_plot.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using ::navfuse::testing::RunCommand;
using ::navfuse::testing::TempDir;

const auto& kFigureIds = ::navfuse::testing::kReportFigureIds;
using ::navfuse::testing::HaveTool;
using ::navfuse::testing::Slurp;

// The d="..." attributes of the <path>s in an SVG, in order. (No std::regex: libstdc++'s
// recursion overflows the stack on paths of 100k points.)
std::vector<std::string> Paths(const std::string& svg) {
  std::vector<std::string> out;
  const std::string open = "<path d=\"";
  for (size_t at = svg.find(open); at != std::string::npos; at = svg.find(open, at + 1)) {
    const size_t b = at + open.size(), e = svg.find('"', b);
    out.push_back(svg.substr(b, e - b));
  }
  return out;
}

struct Extent {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  int moves = 0;
};
Extent PathExtent(const std::string& d) {
  Extent e;
  const char* p = d.c_str();
  while (*p) {
    const char cmd = *p++;
    if (cmd != 'M' && cmd != 'L') continue;
    char* end = nullptr;
    const double x = std::strtod(p, &end);
    const double y = std::strtod(end, &end);
    p = end;
    if (cmd == 'M') ++e.moves;
    e.x0 = std::min(e.x0, x), e.x1 = std::max(e.x1, x);
    e.y0 = std::min(e.y0, y), e.y1 = std::max(e.y1, y);
  }
  return e;
}

std::vector<int> DataPoints(const std::string& text) {
  return ::navfuse::testing::SvgDataPoints(text);
}

TEST(SvgPlotTest, NiceTicks) {
  Ticks t = NiceTicks(0, 10, 5);
  EXPECT_DOUBLE_EQ(t.step, 2);
  EXPECT_EQ(t.values, (std::vector<double>{0, 2, 4, 6, 8, 10}));
  t = NiceTicks(-0.37, 0.52, 4);
  EXPECT_DOUBLE_EQ(t.step, 0.25);
  EXPECT_EQ(t.values, (std::vector<double>{-0.25, 0, 0.25, 0.5}));
  t = NiceTicks(1e-3, 7.3e-3, 6);
  EXPECT_DOUBLE_EQ(t.step, 1e-3);
  EXPECT_EQ(t.values.size(), 7u);
  EXPECT_EQ(FormatTick(0.25, 0.25), "0.25");
  EXPECT_EQ(FormatTick(1500, 500), "1500");
  EXPECT_EQ(FormatTick(-2, 1), "-2");
  EXPECT_EQ(FormatTick(0.3, 0.1), "0.3");
  EXPECT_EQ(FormatTick(2500, 250), "2500");
  EXPECT_EQ(FormatTick(7.5, 2.5), "7.5");
  EXPECT_EQ(FormatTick(-0.0, 0.1), "0.0");
}

TEST(SvgPlotTest, NanAndWrapBreakLines) {
  Plot p;
  p.id = "t";
  PlotSeries s;
  s.name = "a";
  for (int i = 0; i < 10; ++i) s.x.push_back(i), s.y.push_back(i == 5 ? kNaN : i);
  p.series.push_back(s);
  PlotSeries h;
  h.name = "heading";
  h.x = {0, 1, 2, 3};
  h.y = {350, 355, 5, 10};
  h.wrap_period = 360;
  p.series.push_back(h);
  const std::string svg = RenderSvg(p);
  const auto paths = Paths(svg);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(PathExtent(paths[0]).moves, 2);
  EXPECT_EQ(PathExtent(paths[1]).moves, 2);
  EXPECT_EQ(DataPoints(svg), (std::vector<int>{9, 4}));
}

TEST(SvgPlotTest, ThinningKeepsTheShape) {
  Plot p;
  p.id = "thin";
  p.width_px = 760;  // 670 px of plot: at most 4 points per pixel column
  PlotSeries s;
  s.name = "noise";
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < 200000; ++i)
    s.x.push_back(i * 0.01), s.y.push_back(std::sin(i * 1e-4) + g(rng));
  p.series.push_back(s);
  const std::string thin = RenderSvg(p);
  p.max_points = 1000000;
  const std::string full = RenderSvg(p);
  const int drawn = DataPoints(thin).at(0);
  EXPECT_LT(drawn, 4 * 700);
  EXPECT_GT(drawn, 600);
  EXPECT_EQ(DataPoints(full).at(0), 200000);
  const Extent a = PathExtent(Paths(thin).at(0)), b = PathExtent(Paths(full).at(0));
  EXPECT_NEAR(a.y0, b.y0, 0.01);  // the extremes survive
  EXPECT_NEAR(a.y1, b.y1, 0.01);
  EXPECT_NEAR(a.x0, b.x0, 0.01);
  EXPECT_NEAR(a.x1, b.x1, 0.01);
  EXPECT_LT(thin.size(), full.size() / 20);
}

TEST(SvgPlotTest, EqualAspectDrawsCirclesRound) {
  Plot p;
  p.id = "circle";
  p.width_px = 760, p.height_px = 380;  // wide box: a squashed circle would fill it
  PlotSeries s;
  s.name = "circle";
  for (int i = 0; i <= 360; ++i)
    s.x.push_back(5 + std::cos(i * kPi / 180)), s.y.push_back(0.2 * std::sin(i * kPi / 180));
  p.series.push_back(s);
  Extent e = PathExtent(Paths(RenderSvg(p)).at(0));
  const double squashed = (e.x1 - e.x0) / (e.y1 - e.y0);  // not equal aspect: fills the box
  EXPECT_GT(std::abs(squashed - 5.0), 1.0);
  p.equal_aspect = true;
  e = PathExtent(Paths(RenderSvg(p)).at(0));
  EXPECT_NEAR((e.x1 - e.x0) / (e.y1 - e.y0), 5.0, 0.05);
}

TEST(SvgPlotTest, EscapesTextAndIsWellFormed) {
  Plot p;
  p.id = "esc";
  p.title = "a<b & \"c\"";
  p.x_label = "time (s)";
  p.y_label = "ω·V (m/s²)";
  PlotSeries s;
  s.name = "GPS <fix>";
  s.x = {0, 1, 2};
  s.y = {1, 2, 3};
  s.style = SeriesStyle::kMarkers;
  p.series.push_back(s);
  p.spans.push_back({0.5, 1.5, "outage & gap"});
  const std::string svg = RenderSvg(p);
  EXPECT_EQ(svg.find("a<b"), std::string::npos);
  EXPECT_NE(svg.find("a&lt;b &amp; &quot;c&quot;"), std::string::npos);
  EXPECT_NE(svg.find("GPS &lt;fix&gt;"), std::string::npos);
  EXPECT_NE(svg.find("outage &amp; gap"), std::string::npos);
  EXPECT_NE(svg.find("<svg id=\"esc\""), std::string::npos);
  EXPECT_EQ(DataPoints(svg), (std::vector<int>{3}));
  if (HaveTool("xmllint")) {
    TempDir dir;
    std::ofstream(dir.File("p.svg")) << svg;
    std::string out;
    EXPECT_EQ(RunCommand("xmllint --noout --nonet " + dir.File("p.svg"), &out), 0) << out;
  }
}

TEST(ReportTest, Tables) {
  EXPECT_EQ(FormatWithSigma(1.23456, 0.0123), "1.235 ± 0.012");
  EXPECT_EQ(FormatWithSigma(1234.4, 56), "1234 ± 56");
  EXPECT_EQ(FormatWithSigma(2.0, kNaN), "2");
  Calibration e, s;
  e.x_c_m = 1.234;
  s.x_c_m = 0.15;
  s.velocity_scale = 0;  // a sigma: no "± 1" for the scale
  Calibration truth;
  truth.x_c_m = 1.2;
  const ReportTable t =
      EstimatesTable({{"baseline", &e, &s, kMotionTerms}, {"smoother", &e, &s}, {"truth", &truth}});
  ASSERT_EQ(t.rows.size(), 19u);
  EXPECT_EQ(t.header,
            (std::vector<std::string>{"quantity", "baseline", "smoother", "truth", "unit"}));
  EXPECT_EQ(t.rows[16],
            (std::vector<std::string>{"lever arm x_c", "1.23 ± 0.15", "1.23 ± 0.15", "1.2", "m"}));
  // What an estimator does not estimate shows "—", not a default value.
  EXPECT_EQ(t.rows[0][1], "—");
  EXPECT_EQ(t.rows[15][1], "—");
  EXPECT_EQ(t.rows[15][2], "1");
  const ReportTable m = JsonColumnsTable(
      "metrics", "Metrics",
      {{"filter", {{"heading", {{"rms_deg", 3.1}}}, {"return_m", 40.0}}},
       {"smoother", {{"heading", {{"rms_deg", 2.4}}}, {"outage", {{"rms_m", 5.5}}}}}});
  EXPECT_EQ(m.header, (std::vector<std::string>{"metric", "filter", "smoother"}));
  ASSERT_EQ(m.rows.size(), 3u);
  EXPECT_EQ(m.rows[0], (std::vector<std::string>{"heading.rms_deg", "3.1", "2.4"}));
  EXPECT_EQ(m.rows[2], (std::vector<std::string>{"outage.rms_m", "", "5.5"}));
}

// A synthetic drive: circles, then a winding route with two GPS outages.
// A named series or track (TimeSeries, EnuTrack) with an optional colour, drawn as points.
template <class T>
T Named(const char* name, const char* color = "", bool markers = false) {
  T s;
  s.name = name;
  s.color = color;
  s.markers = markers;
  return s;
}
TimeSeries Series(const char* name, const char* color = "", bool markers = false) {
  return Named<TimeSeries>(name, color, markers);
}
EnuTrack Track(const char* name, const char* color = "", bool markers = false) {
  return Named<EnuTrack>(name, color, markers);
}

ReportData DemoData() {
  ReportData d;
  const double t0 = 1711303183.0, dt = 0.1, dur = 1200;
  const double b[2] = {0.12, -0.07};
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  TimeSeries mag_raw = Series("magnetometer (raw)"), mag_cal = Series("magnetometer (calibrated)"),
             gyro = Series("gyro integrated"), filt = Series("complementary filter"),
             smooth = Series("smoother"), vn = Series("VN-100");
  TimeSeries gps_speed = Series("GPS speed", "#2ca02c", true);
  TimeSeries imu_raw = Series("IMU integrated (raw)"),
             imu_adj = Series("IMU integrated (adjusted)");
  TimeSeries wv = Series("ω·Ẋ"), ay = Series("a_y measured");
  TimeSeries xc_win = Series("x_c per 60 s window", "", true), xc_ls = Series("x_c least squares");
  EnuTrack gps = Track("GPS", "#2ca02c", true), dr = Track("dead reckoning (baseline)"),
           sm = Track("smoother");
  double psi = 0, e = 0, n = 0, e_dr = 0, n_dr = 0, drift = 0;
  for (double t = 0; t <= dur; t += dt) {
    const double v = t < 120 ? 5 : 12 + 4 * std::sin(t / 45);
    const double omega = t < 120 ? 0.35 : 0.25 * std::sin(t / 30);
    psi += omega * dt;
    e += v * std::sin(psi) * dt, n += v * std::cos(psi) * dt;
    drift += 0.002 * dt;
    e_dr += v * std::sin(psi + drift) * dt, n_dr += v * std::cos(psi + drift) * dt;
    const double hx = 0.2 * std::cos(psi), hy = -0.2 * std::sin(psi);
    const double rx = b[0] + 1.25 * hx + 0.1 * hy + 0.003 * g(rng);
    const double ry = b[1] + 0.1 * hx + 0.8 * hy + 0.003 * g(rng);
    const double ts = t0 + t;
    d.mag_t_s.push_back(ts);
    d.mag_raw_x_gauss.push_back(rx), d.mag_raw_y_gauss.push_back(ry);
    d.mag_cal_x_gauss.push_back(hx), d.mag_cal_y_gauss.push_back(hy);
    auto deg = [](double a) { return std::fmod(std::fmod(a * 180 / kPi, 360) + 360, 360); };
    const double raw_heading = std::atan2(-(ry - 0.0), rx);
    mag_raw.t_s.push_back(ts), mag_raw.value.push_back(deg(-raw_heading));
    mag_cal.t_s.push_back(ts), mag_cal.value.push_back(deg(psi + 0.05 * g(rng)));
    gyro.t_s.push_back(ts), gyro.value.push_back(deg(psi + drift));
    filt.t_s.push_back(ts), filt.value.push_back(deg(psi + 0.02 * g(rng)));
    smooth.t_s.push_back(ts), smooth.value.push_back(deg(psi));
    vn.t_s.push_back(ts), vn.value.push_back(deg(psi + 0.1));
    imu_raw.t_s.push_back(ts), imu_raw.value.push_back(v + 0.01 * t);
    imu_adj.t_s.push_back(ts), imu_adj.value.push_back(v + 0.2 * g(rng));
    wv.t_s.push_back(ts), wv.value.push_back(omega * v);
    ay.t_s.push_back(ts), ay.value.push_back(omega * v + 0.3 * g(rng));
    sm.t_s.push_back(ts), sm.east_m.push_back(e), sm.north_m.push_back(n);
    dr.t_s.push_back(ts), dr.east_m.push_back(e_dr), dr.north_m.push_back(n_dr);
    if (std::fmod(t + 1e-9, 1.0) < dt / 2) {
      gps_speed.t_s.push_back(ts), gps_speed.value.push_back(v + 0.1 * g(rng));
      gps.t_s.push_back(ts), gps.east_m.push_back(e + 2 * g(rng)),
          gps.north_m.push_back(n + 2 * g(rng));
    }
    if (std::fmod(t + 1e-9, 60.0) < dt / 2 && t > 0) {
      xc_win.t_s.push_back(ts), xc_win.value.push_back(1.2 + 0.3 * g(rng));
    }
  }
  xc_ls.t_s = {t0, t0 + dur};
  xc_ls.value = {1.25, 1.25};
  d.calibration_windows = {{t0, t0 + 120}};
  d.gps_outages = {{t0 + 600, t0 + 660}, {t0 + 900, t0 + 960}};
  d.heading_deg = {filt, smooth, vn};
  d.heading_sources_deg = {mag_raw, mag_cal, gyro, filt};
  // Errors against the smoother's heading, which is the truth here.
  for (const TimeSeries* s : {&filt, &vn}) {
    TimeSeries e{s->name, s->t_s, {}};
    for (size_t i = 0; i < s->value.size(); ++i)
      e.value.push_back(std::remainder(s->value[i] - smooth.value[i], 360.0));
    d.heading_error_deg.push_back(std::move(e));
  }
  d.speed_m_s = {gps_speed, imu_raw, imu_adj};
  d.lateral_m_s2 = {ay, wv};  // the model on top of the noisy measurement
  d.x_c_m = {xc_win, xc_ls};
  d.tracks = {gps, dr, sm};
  return d;
}

Report DemoReport() {
  Report r;
  r.title = "navfuse report — demo drive";
  r.subtitle = "navfuse smooth demo.log -o out (synthetic data)";
  const auto figs = BuildStandardFigures(DemoData());
  ReportSection cal{"calibration", "Magnetometer calibration", {}};
  ReportSection nav{"navigation", "Heading, speed and trajectory", {}};
  for (const ReportFigure& f : figs)
    (f.plot.id.rfind("fig-mag", 0) == 0 ? cal : nav).items.push_back(f);
  Calibration e, s;
  e.hard_iron_gauss = {0.12, -0.07, 0.01};
  s.hard_iron_gauss = {0.001, 0.001, 0.05};
  s.soft_iron.setZero();  // not estimated here: no sigma shown
  s.velocity_scale = 0;
  e.x_c_m = 1.25, s.x_c_m = 0.2;
  cal.items.insert(cal.items.begin(), ReportText{"Fit on 1200 samples of the circles."});
  cal.items.push_back(EstimatesTable({{"estimate", &e, &s}}));
  ReportSection metrics{"metrics", "Metrics", {}};
  metrics.items.push_back(
      JsonColumnsTable("metrics-table", "Filter against smoother",
                       {{"filter", {{"heading_rms_deg", 3.2}, {"outage_rms_m", 38.0}}},
                        {"smoother", {{"heading_rms_deg", 2.3}, {"outage_rms_m", 5.1}}}}));
  r.sections = {cal, nav, metrics};
  r.options = {{"smoother", {{"knot_hz", 5}, {"robust", "huber"}}}, {"outage", "60:300"}};
  return r;
}

TEST(ReportTest, StandardFiguresAndSelfContainedHtml) {
  const auto figs = BuildStandardFigures(DemoData());
  ASSERT_EQ(figs.size(), std::size(kFigureIds));
  for (size_t i = 0; i < figs.size(); ++i) EXPECT_EQ(figs[i].plot.id, kFigureIds[i]);
  EXPECT_TRUE(BuildStandardFigures(ReportData{}).empty());
  const std::string html = RenderReportHtml(DemoReport());
  for (const char* id : kFigureIds)
    EXPECT_NE(html.find(std::string("<svg id=\"") + id + "\""), std::string::npos) << id;
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_EQ(html.find("url(http"), std::string::npos);
  EXPECT_NE(html.find("<td>smoother.knot_hz</td><td class=\"num\">5</td>"), std::string::npos);
  EXPECT_NE(html.find("navfuse report — demo drive"), std::string::npos);
  for (int n : DataPoints(html)) EXPECT_GT(n, 0);
  EXPECT_LT(html.size(), 3u << 20);  // thinning keeps the page small
}

// Opens report.html in headless Chromium and checks, in the DOM the browser built, that every
// figure is there with non-empty plotted data.
TEST(ReportTest, OpensInHeadlessChromium) {
  if (!HaveTool("chromium")) GTEST_SKIP() << "chromium not installed (Debian package chromium)";
  TempDir dir;
  const std::string path = dir.File("report.html");
  ASSERT_TRUE(WriteReportHtml(DemoReport(), path));
  if (const char* keep = std::getenv("NAVFUSE_REPORT_DEMO_OUT"))
    std::filesystem::copy_file(path, keep, std::filesystem::copy_options::overwrite_existing);
  std::string dom, log;
  const auto start = std::chrono::steady_clock::now();
  const int rc = ::navfuse::testing::DumpDomWithChromium(path, dir.path().string(), &dom, &log);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(rc, 0) << "chromium failed after " << secs << " s:\n" << log.substr(0, 2000);
  EXPECT_EQ(::navfuse::testing::CheckReportFigures(dom), "");
  // The browser parsed the inline SVG as SVG: the figures sit inside <figure> elements.
  EXPECT_NE(dom.find("<figure id=\"figure-fig-heading\"><svg id=\"fig-heading\""),
            std::string::npos);
}

}  // namespace
}  // namespace navfuse
