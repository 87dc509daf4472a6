// Whole-process timing of the navfuse program: wall time, the child's user + system CPU time and
// peak resident set (wait4), and MB/s of input for the readers, per second of wall and of CPU. The
// program run is NAVFUSE_BIN, else the navfuse of this build tree. With
// NAVFUSE_BIN_BEFORE=/path/to/navfuse every job is registered twice, /before then /after, so that
// one run measures both under the same load:
//   NAVFUSE_BIN_BEFORE=old/navfuse bench_jobs --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true --benchmark_enable_random_interleaving=true
// (scripts/bench_jobs.sh builds the old program and runs this). The simulated drives are made
// once per process by NAVFUSE_BIN into a temporary folder removed at exit; that is not timed.
// ru_maxrss of a spawned child starts from the parent's peak (a few MB here), so peak_rss_mb is
// exact only above that.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

extern char** environ;

namespace navfuse {
namespace {

namespace fs = std::filesystem;

struct ChildRun {
  std::string error;  // empty when the program ran and exited with status 0
  double user_s = 0;
  double sys_s = 0;
  double peak_rss_mb = 0;
};

double Seconds(const timeval& tv) { return tv.tv_sec + tv.tv_usec * 1e-6; }

std::string ExitError(const std::string& what, int status) {
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    return what + " exited with status " + std::to_string(WEXITSTATUS(status));
  }
  if (WIFSIGNALED(status))
    return what + " was killed by signal " + std::to_string(WTERMSIG(status));
  return "";
}

// Runs args[0] (a path) with stdin, stdout and stderr on /dev/null and waits for it.
ChildRun RunProgram(const std::vector<std::string>& args) {
  ChildRun run;
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawn_error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  const std::string what = args[0] + (args.size() > 1 ? " " + args[1] : "");
  if (spawn_error != 0) {
    run.error = "cannot run " + what + ": " + std::strerror(spawn_error);
    return run;
  }
  int status = 0;
  rusage usage{};
  while (wait4(pid, &status, 0, &usage) < 0) {
    if (errno != EINTR) {
      run.error = "wait4 on " + what + ": " + std::strerror(errno);
      return run;
    }
  }
  run.user_s = Seconds(usage.ru_utime);
  run.sys_s = Seconds(usage.ru_stime);
  run.peak_rss_mb = usage.ru_maxrss / 1024.0;  // Linux: kilobytes
  run.error = ExitError(what, status);
  return run;
}

std::string EnvOr(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::string(v) : fallback;
}

// The program under test ("after"), which also makes the simulated drives.
const std::string& AfterBinary() {
  static const std::string path = fs::absolute(EnvOr("NAVFUSE_BIN", NAVFUSE_BIN_DEFAULT)).string();
  return path;
}

// One temporary folder per process, removed with everything in it at exit.
const fs::path& TempDir() {
  struct Dir {
    fs::path path;
    Dir() {
      std::string pattern = (fs::temp_directory_path() / "navfuse_job_bench.XXXXXX").string();
      if (mkdtemp(pattern.data()) == nullptr) {
        std::fprintf(stderr, "bench_jobs: mkdtemp %s: %s\n", pattern.c_str(), std::strerror(errno));
        std::exit(1);
      }
      path = pattern;
    }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

// The recordings a job reads, or why there are none.
struct Input {
  std::vector<std::string> paths;
  std::string error;
};

// `navfuse simulate --duration S --seed 1`, made on first use.
const Input& SimulatedDrive(int duration_s) {
  static std::map<int, Input> drives;
  auto it = drives.find(duration_s);
  if (it != drives.end()) return it->second;
  const std::string name = "sim_" + std::to_string(duration_s) + "s";
  const std::string log = (TempDir() / (name + ".log")).string();
  const std::string truth = (TempDir() / (name + "_truth.json")).string();
  const ChildRun run = RunProgram({AfterBinary(), "simulate", "-o", log, "--truth", truth,
                                   "--duration", std::to_string(duration_s), "--seed", "1"});
  Input in;
  if (run.error.empty()) {
    in.paths = {log};
  } else {
    in.error = "making the simulated drive: " + run.error;
  }
  return drives.emplace(duration_s, in).first->second;
}

Input Existing(const std::vector<fs::path>& paths, const std::string& what) {
  Input in;
  for (const fs::path& p : paths) {
    if (!fs::exists(p)) {
      in.error = what + " not found: " + p.lexically_normal().string();
      return in;
    }
    in.paths.push_back(p.lexically_normal().string());
  }
  return in;
}

Input DefaultDrive() {
  return Existing({fs::path(NAVFUSE_SOURCE_DIR) / "datasets/default/drive.log"}, "default drive");
}

Input Freecode23() {
  const fs::path dir =
      fs::path(NAVFUSE_SOURCE_DIR) / "../shared/datasets/nu-s24-freecode23/first_test";
  return Existing({dir / "town_imu.csv", dir / "town_gps.csv"},
                  "freecode23 recording of ../shared/datasets");
}

enum class Output { kNone, kFolder, kDriveLog };

struct Job {
  std::string name;                  // benchmark name
  std::string command;               // navfuse subcommand
  std::function<Input()> input;      // its recordings
  std::vector<std::string> options;  // after the recordings
  Output output = Output::kNone;     // what -o names
  bool input_rate = false;           // report MB/s of input
  benchmark::TimeUnit unit = benchmark::kSecond;
};

std::vector<Job> Jobs() {
  auto sim = [](int s) { return [s] { return SimulatedDrive(s); }; };
  return {
      {"smooth/sim_1h", "smooth", sim(3600), {}, Output::kFolder},
      {"smooth/sim_2h", "smooth", sim(7200), {}, Output::kFolder},
      {"compare/default_10min", "compare", DefaultDrive, {}, Output::kFolder},
      {"smooth/freecode23_outage", "smooth", Freecode23, {"--outage", "60:180"}, Output::kFolder},
      {"info/sim_1h", "info", sim(3600), {}, Output::kNone, true, benchmark::kMillisecond},
      {"import/sim_1h", "import", sim(3600), {}, Output::kDriveLog, true, benchmark::kMillisecond},
      {"info/freecode23", "info", Freecode23, {}, Output::kNone, true, benchmark::kMillisecond},
  };
}

double InputMb(const Input& input) {
  double bytes = 0;
  for (const std::string& p : input.paths) bytes += static_cast<double>(fs::file_size(p));
  return bytes / 1e6;
}

std::vector<std::string> Arguments(const Job& job, const Input& input, const std::string& binary,
                                   const fs::path& out) {
  std::vector<std::string> args{binary, job.command};
  args.insert(args.end(), input.paths.begin(), input.paths.end());
  args.insert(args.end(), job.options.begin(), job.options.end());
  if (job.output == Output::kFolder) args.insert(args.end(), {"-o", out.string()});
  if (job.output == Output::kDriveLog) args.insert(args.end(), {"-o", (out / "x.log").string()});
  return args;
}

void RunJob(benchmark::State& state, const Job& job, const std::string& binary,
            const std::string& out_name) {
  const Input input = job.input();
  if (!input.error.empty()) {
    state.SkipWithError(input.error.c_str());
    return;
  }
  const fs::path out = TempDir() / out_name;
  fs::create_directories(out);
  const std::vector<std::string> args = Arguments(job, input, binary, out);
  double user_s = 0, sys_s = 0, peak_rss_mb = 0;
  for (auto _ : state) {
    const ChildRun run = RunProgram(args);
    if (!run.error.empty()) {
      state.SkipWithError(run.error.c_str());
      break;
    }
    user_s += run.user_s;
    sys_s += run.sys_s;
    peak_rss_mb = std::max(peak_rss_mb, run.peak_rss_mb);
  }
  using benchmark::Counter;
  state.counters["cpu_s"] = Counter(user_s + sys_s, Counter::kAvgIterations);
  state.counters["user_s"] = Counter(user_s, Counter::kAvgIterations);
  state.counters["sys_s"] = Counter(sys_s, Counter::kAvgIterations);
  state.counters["peak_rss_mb"] = peak_rss_mb;
  if (job.input_rate) {
    const double mb = InputMb(input);
    state.counters["input_mb"] = mb;
    state.counters["MB/s"] = Counter(mb, Counter::kIsIterationInvariantRate);
    // Per second of the child's CPU: steadier than wall time on a loaded machine.
    const double cpu_s = user_s + sys_s;
    if (cpu_s > 0) state.counters["cpu_MB/s"] = mb * state.iterations() / cpu_s;
  }
}

struct Variant {
  std::string suffix;
  std::string binary;
};

std::vector<Variant> Variants() {
  const std::string before = EnvOr("NAVFUSE_BIN_BEFORE", "");
  if (before.empty()) return {{"", AfterBinary()}};
  return {{"/before", fs::absolute(before).string()}, {"/after", AfterBinary()}};
}

// Each job's variants next to each other, so that slow spells of the machine hit both.
void RegisterJobs() {
  int n = 0;
  for (const Job& job : Jobs()) {
    for (const Variant& v : Variants()) {
      const std::string out_name = "out" + std::to_string(n++);
      auto* b = benchmark::RegisterBenchmark(
          (job.name + v.suffix).c_str(),
          [job, v, out_name](benchmark::State& state) { RunJob(state, job, v.binary, out_name); });
      b->UseRealTime()->Unit(job.unit);
      if (job.unit == benchmark::kSecond) b->Iterations(1);  // a run is seconds
    }
  }
}

}  // namespace
}  // namespace navfuse

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  navfuse::RegisterJobs();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
