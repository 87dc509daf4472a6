// navfuse: one program, one subcommand per step of the user's job (DESIGN.md).
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iterator>
#include <string>

#include "apps/commands.h"

namespace {

// Reading an hour's drive log touches ~50 MB of heap for the first time (a string per line, the
// samples beside them): in 4 kB pages the page faults were half of `info`'s time. The heap is
// grown by kHeapPad at once and that span asked for in 2 MB pages, which the kernel gives where
// transparent huge pages are on request ("madvise"), as glibc's glibc.malloc.hugetlb=1 does
// (info of the 1 h log: 263 -> 123 ms CPU). Untouched, the span costs only address space.
void HeapInLargePages() {
  constexpr size_t kHeapPad = size_t{128} << 20;
  constexpr uintptr_t kLargePage = uintptr_t{2} << 20;
  mallopt(M_TOP_PAD, kHeapPad);
  void* probe = std::malloc(size_t{1} << 20);  // more than the heap has left: it grows
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(probe) + kLargePage - 1) & ~(kLargePage - 1);
  const uintptr_t end = reinterpret_cast<uintptr_t>(sbrk(0)) & ~(kLargePage - 1);
  if (probe != nullptr && end > begin)
    madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  std::free(probe);
}

// The solves outgrow that span (an hour's smooth peaks at ~570 MB, half of it on the outage
// re-solve's thread, whose heaps are its own): with glibc.malloc.hugetlb=1 glibc asks for every
// heap in 2 MB pages as it grows, the threads' and the large blocks' too, and the solves' TLB
// misses go with the 4 kB pages (smooth of the 1 h drive: user time 3.9 -> 3.2 s). The tunable
// is read only as a process starts, so the commands that solve start navfuse once more with it
// (~10 ms: the other commands' heaps fit the span above), unless the environment sets it
// already (the user's choice, and the second start's).
void RestartWithLargePages(int argc, char** argv) {
  constexpr const char* kTunable = "glibc.malloc.hugetlb";
  const char* solving[] = {"smooth", "compare", "filter", "calibrate"};
  if (argc < 2 || std::none_of(std::begin(solving), std::end(solving),
                               [&](const char* c) { return std::strcmp(argv[1], c) == 0; }))
    return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, kTunable) != nullptr) return;
  std::string value = std::string(kTunable) + "=1";
  if (tunables != nullptr && *tunables != '\0') value = std::string(tunables) + ":" + value;
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);  // returns only where it failed: go on in 4 kB pages
}

}  // namespace

int main(int argc, char** argv) {
  RestartWithLargePages(argc, argv);
  // The solves allocate and free tens of MB per pass (Ceres' programs and Jacobians): keep
  // freed memory in the heap (up to glibc's largest mmap threshold) rather than returning it
  // to the kernel and faulting it back in, page by page.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  HeapInLargePages();
  CLI::App app{
      "navfuse: VN-100 IMU + GPS drives to calibration, heading, speed and trajectory, "
      "by factor-graph smoothing with a classical baseline beside it"};
  navfuse::apps::SetCommandLine(argc, argv);
  app.require_subcommand(1);
  app.set_version_flag("--version", "navfuse 0.1.0");
  navfuse::apps::AddInfoCommand(app);
  navfuse::apps::AddImportCommand(app);
  navfuse::apps::AddRecordCommand(app);
  navfuse::apps::AddReplayCommand(app);
  navfuse::apps::AddSimulateCommand(app);
  navfuse::apps::AddCalibrateCommand(app);
  navfuse::apps::AddFilterCommand(app);
  navfuse::apps::AddSmoothCommand(app);
  navfuse::apps::AddCompareCommand(app);
  navfuse::apps::AddSendCalibrationCommand(app);
  const std::string unknown = navfuse::apps::UnknownCommandMessage(app, argc, argv);
  if (!unknown.empty()) {
    std::fprintf(stderr, "navfuse: %s\n", unknown.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const navfuse::apps::CommandError& e) {
    std::fprintf(stderr, "navfuse: %s\n", e.message.c_str());
    return e.code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navfuse: %s\n", e.what());
    return 1;
  }
  return 0;
}
