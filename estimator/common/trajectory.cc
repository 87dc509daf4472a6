#include "estimator/common/trajectory.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "estimator/common/text_output.h"

namespace navfuse {
namespace {
constexpr const char* kColumns[] = {"time_s",  "lat_deg",     "lon_deg",  "east_m",
                                    "north_m", "heading_deg", "speed_m_s"};
constexpr size_t kNumColumns = sizeof(kColumns) / sizeof(kColumns[0]);
}  // namespace

Status WriteTrajectoryCsv(const Trajectory& t, const std::string& path) {
  std::string s;
  s.reserve((80 + 12 * t.extra_columns.size()) * (t.rows.size() + 1));
  for (size_t i = 0; i < kNumColumns; ++i) s.append(i ? "," : "").append(kColumns[i]);
  for (const auto& c : t.extra_columns) s.append(",").append(c);
  s += '\n';
  for (const auto& r : t.rows) {
    double h = std::fmod(r.heading_deg, 360.0);
    if (h < 0) h += 360.0;
    const auto field = [&s](double v, int decimals) {
      s += ',';
      AppendFixed(&s, v, decimals);
    };
    AppendFixed(&s, r.time_s, 6);
    field(r.lat_deg, 9);
    field(r.lon_deg, 9);
    field(r.east_m, 4);
    field(r.north_m, 4);
    field(h, 4);
    field(r.speed_m_s, 4);
    for (double v : r.extra) {
      s += ',';
      AppendGeneral(&s, v, 9);
    }
    s += '\n';
  }
  return WriteTextFile(path, s);
}

Status ReadTrajectoryCsv(const std::string& path, Trajectory* t) {
  std::ifstream in(path);
  if (!in) return Status::Error(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) return Status::Error(path + ": empty file");
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(cell);
  }
  if (header.size() < kNumColumns) return Status::Error(path + ":1: not a trajectory.csv header");
  for (size_t i = 0; i < kNumColumns; ++i) {
    if (header[i] != kColumns[i])
      return Status::Error(path + ":1: expected column '" + kColumns[i] + "'");
  }
  t->extra_columns.assign(header.begin() + kNumColumns, header.end());
  t->rows.clear();
  int64_t n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      double x = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str()) x = NAN;
      v.push_back(x);
    }
    if (v.size() != header.size())
      return Status::Error(path + ":" + std::to_string(n) + ": wrong number of columns");
    TrajectoryRow r{v[0], v[1], v[2], v[3], v[4], v[5], v[6], {}};
    r.extra.assign(v.begin() + kNumColumns, v.end());
    t->rows.push_back(std::move(r));
  }
  return Status::Ok();
}

}  // namespace navfuse
