// Parsing speed: sentences/s of ParseSentence, MB/s of reading a whole drive log
// (ReadRecordings: read, parse, merge, order) and of writing it back (WriteDriveLog, what
// `import` does after reading). The drive log is datasets/default/drive.log, or
// NAVFUSE_BENCH_LOG, or a synthetic 10-minute 40 Hz drive when neither exists.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/drive_log.h"
#include "drivers/recording.h"
#include "drivers/sentences.h"

namespace navfuse {
namespace {

std::string SyntheticLog() {
  std::string path = (std::filesystem::temp_directory_path() / "navfuse_bench_drive.log").string();
  std::ofstream out(path);
  out << kDriveLogMagic << "\n";
  const double t0 = 1711303183.0;
  for (int i = 0; i < 40 * 600; ++i) {
    double t = t0 + i / 40.0;
    ImuSample s;
    s.yaw_rad = std::fmod(i * 0.001, 3.0);
    s.pitch_rad = 0.01;
    s.roll_rad = -0.02;
    s.mag_gauss = {0.35 + 1e-4 * (i % 7), 0.10, -0.10};
    s.accel_m_s2 = {0.1, 0.5, -9.9};
    s.gyro_rad_s = {0.0004, 0.0008, 0.02 * std::sin(i * 0.01)};
    out << FormatTimeNs(static_cast<int64_t>(t * 1e9)) << " imu " << EncodeVnymr(s) << "\n";
    if (i % 40 == 0) {
      GpsFix f;
      f.t_s = t + 0.19;
      f.lat_deg = 42.3371 + i * 1e-7;
      f.lon_deg = -71.0895;
      f.alt_m = 10;
      f.hdop = 1.2;
      f.satellites = 8;
      out << FormatTimeNs(static_cast<int64_t>((t + 0.19) * 1e9)) << " gps " << EncodeGga(f)
          << "\n";
    }
  }
  return path;
}

const std::string& LogPath() {
  static const std::string path = [] {
    if (const char* env = std::getenv("NAVFUSE_BENCH_LOG")) return std::string(env);
    std::string def = std::string(NAVFUSE_SOURCE_DIR) + "/datasets/default/drive.log";
    if (std::filesystem::exists(def)) return def;
    return SyntheticLog();
  }();
  return path;
}

std::vector<std::string> SentencesOf(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> v;
  std::string line;
  while (std::getline(in, line)) {
    size_t d = line.find('$');
    if (d != std::string::npos) v.push_back(line.substr(d));
  }
  return v;
}

void BM_ParseSentence(benchmark::State& state) {
  static const std::vector<std::string> sentences = SentencesOf(LogPath());
  size_t bytes = 0;
  for (const auto& s : sentences) bytes += s.size() + 1;
  for (auto _ : state) {
    for (const auto& s : sentences) benchmark::DoNotOptimize(ParseSentence(s));
  }
  state.SetItemsProcessed(state.iterations() * sentences.size());
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_ParseSentence)->Unit(benchmark::kMillisecond);

void BM_ReadDriveLog(benchmark::State& state) {
  const std::string& path = LogPath();
  size_t bytes = std::filesystem::file_size(path);
  size_t lines = 0;
  for (auto _ : state) {
    Drive d;
    Status st = ReadRecordings({path}, ReadOptions{}, &d);
    if (!st.ok()) state.SkipWithError(st.message().c_str());
    lines = d.lines.size();
    benchmark::DoNotOptimize(d);
  }
  state.SetItemsProcessed(state.iterations() * lines);
  state.SetBytesProcessed(state.iterations() * bytes);
  state.SetLabel(path);
}
BENCHMARK(BM_ReadDriveLog)->Unit(benchmark::kMillisecond);

void BM_WriteDriveLog(benchmark::State& state) {
  Drive d;
  Status st = ReadRecordings({LogPath()}, ReadOptions{}, &d);
  if (!st.ok()) {
    state.SkipWithError(st.message().c_str());
    return;
  }
  const std::string out =
      (std::filesystem::temp_directory_path() / "navfuse_bench_write.log").string();
  for (auto _ : state) {
    Status ws = WriteDriveLog(d, out);
    if (!ws.ok()) state.SkipWithError(ws.message().c_str());
  }
  state.SetItemsProcessed(state.iterations() * d.lines.size());
  state.SetBytesProcessed(state.iterations() * std::filesystem::file_size(out));
  std::filesystem::remove(out);
}
BENCHMARK(BM_WriteDriveLog)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace navfuse

BENCHMARK_MAIN();
