// navfuse: one program, one subcommand per step of the user's job (DESIGN.md).
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "apps/commands.h"

int main(int argc, char** argv) {
  // The solves allocate and free tens of MB per pass (Ceres' programs and Jacobians): keep
  // freed memory in the heap (up to glibc's largest mmap threshold) rather than returning it
  // to the kernel and faulting it back in, page by page.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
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
