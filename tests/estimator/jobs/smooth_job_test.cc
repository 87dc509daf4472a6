// smooth written as soon as it is computed (RunSmoothJob: outage/trajectory.csv and baseline/
// written on the re-solve's thread beside the smoother's marginals) against the same job
// computed, then written (ComputeJob and Write): the same files in the same list and order, the
// same bytes, the same steps, and an error in a write beside the solve is the job's, as it is
// when Write meets it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "estimator/jobs/pipeline.h"
#include "estimator/simulation/simulator.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::TempDir;

const Drive& SharedDrive() {
  static const Drive drive = [] {
    SimulatorOptions so;
    so.seed = 13;
    so.duration_s = 420;
    return Simulate(so).drive;
  }();
  return drive;
}

JobRequest Request(const std::string& out_dir) {
  JobRequest r;
  r.command = "smooth";
  r.inputs = {"simulated drive"};
  r.out_dir = out_dir;
  r.calibration_options.bootstrap_samples = 20;
  return r;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> StepNames(const JobOutput& out) {
  std::vector<std::string> names;
  for (const auto& s : out.summary["solver"]["steps"]) names.push_back(s["step"]);
  return names;
}

TEST(SmoothJob, FilesWrittenBesideTheSolveAreTheFilesWrittenAfterIt) {
  TempDir tmp;
  const JobRequest beside = Request(tmp.File("beside")), after = Request(tmp.File("after"));
  JobOutput a, b;
  ASSERT_TRUE(RunSmoothJob(SharedDrive(), beside, &a).ok());
  std::unique_ptr<JobRun> run;
  ASSERT_TRUE(ComputeJob(SharedDrive(), after, &run).ok());
  ASSERT_TRUE(run->Write(after, &b).ok());
  EXPECT_EQ(a.files, b.files);
  EXPECT_EQ(StepNames(a), StepNames(b));
  int compared = 0;
  for (const std::string& f : a.files) {
    if (f.rfind("outage/", 0) != 0 && f.rfind("baseline/", 0) != 0) continue;
    EXPECT_EQ(Slurp(beside.out_dir + "/" + f), Slurp(after.out_dir + "/" + f)) << f;
    ++compared;
  }
  EXPECT_GE(compared, 2);
  for (const auto& s : a.summary["solver"]["steps"])
    if (s["step"] == "write.baseline") EXPECT_GT(s["seconds"].get<double>(), 0.0);
}

TEST(SmoothJob, AnErrorInAWriteBesideTheSolveIsTheJobsError) {
  TempDir tmp;
  for (const std::string name : {"beside", "after"}) {
    std::filesystem::create_directories(tmp.File(name));
    std::ofstream(tmp.File(name) + "/baseline") << "a file where baseline/ goes\n";
  }
  const JobRequest beside = Request(tmp.File("beside")), after = Request(tmp.File("after"));
  JobOutput a, b;
  const Status sa = RunSmoothJob(SharedDrive(), beside, &a);
  std::unique_ptr<JobRun> run;
  ASSERT_TRUE(ComputeJob(SharedDrive(), after, &run).ok());
  const Status sb = run->Write(after, &b);
  ASSERT_FALSE(sa.ok());
  ASSERT_FALSE(sb.ok());
  EXPECT_NE(sa.message().find(beside.out_dir + "/baseline: cannot create"), std::string::npos)
      << sa.message();
  std::string expected = sb.message();
  expected.replace(expected.find(after.out_dir), after.out_dir.size(), beside.out_dir);
  EXPECT_EQ(sa.message(), expected);
  // Written up to the error, as Write writes: the trajectories, not the tracks.
  EXPECT_TRUE(std::filesystem::exists(beside.out_dir + "/outage/trajectory.csv"));
  EXPECT_FALSE(std::filesystem::exists(beside.out_dir + "/summary.json"));
}

}  // namespace
}  // namespace navfuse
