// The commands that solve start navfuse once more with glibc's malloc in 2 MB pages
// (apps/navfuse.cc), keeping the tunables their environment sets.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "tests/test_util.h"

extern char** environ;

namespace navfuse::testing {
namespace {

// The environment of a `navfuse calibrate` started with GLIBC_TUNABLES=`tunables` (nullptr: none),
// from GLIBC_TUNABLES on, its entries joined by spaces (glibc ends the variable after the tunables
// it parsed by writing a NUL into it), read from /proc while navfuse waits on a pipe for its
// input; empty where it never showed the hugetlb tunable within 10 s.
std::string TunablesOfARunningNavfuse(const char* tunables) {
  const std::string key = "GLIBC_TUNABLES=";
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e)
    if (std::strncmp(*e, key.c_str(), key.size()) != 0) env.emplace_back(*e);
  if (tunables != nullptr) env.push_back(key + tunables);
  std::vector<char*> envp;
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const std::string binary = NavfuseBinary();
  char* argv[] = {const_cast<char*>("navfuse"),          const_cast<char*>("calibrate"),
                  const_cast<char*>("/dev/stdin"),       const_cast<char*>("-o"),
                  const_cast<char*>("/nonexistent/out"), nullptr};
  int fd[2];
  if (pipe(fd) != 0) return "pipe failed";
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fd[0], 0);
    close(fd[0]);
    close(fd[1]);
    execve(binary.c_str(), argv, envp.data());
    _exit(127);
  }
  close(fd[0]);
  std::string found;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (found.find("hugetlb") == std::string::npos && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::ifstream in("/proc/" + std::to_string(pid) + "/environ");
    const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t at = all.find(key);
    found = at == std::string::npos ? "" : all.substr(at + key.size());
    std::replace(found.begin(), found.end(), '\0', ' ');
  }
  close(fd[1]);  // end of input: navfuse says it is not a recording and exits
  int status = 0;
  waitpid(pid, &status, 0);
  return found.find("hugetlb") == std::string::npos ? "" : found;
}

TEST(LargePages, NavfuseRunsWithGlibcsHeapInLargePages) {
  EXPECT_EQ(TunablesOfARunningNavfuse(nullptr).rfind("glibc.malloc.hugetlb=1", 0), 0u);
  const std::string kept = TunablesOfARunningNavfuse("glibc.malloc.arena_max=4");
  EXPECT_EQ(kept.rfind("glibc.malloc.arena_max=4", 0), 0u) << kept;
  EXPECT_NE(kept.find("glibc.malloc.hugetlb=1"), std::string::npos) << kept;
}

TEST(LargePages, TheUsersOwnChoiceIsKept) {
  const std::string kept = TunablesOfARunningNavfuse("glibc.malloc.hugetlb=0");
  EXPECT_EQ(kept.rfind("glibc.malloc.hugetlb=0", 0), 0u) << kept;
  EXPECT_EQ(kept.find("hugetlb=1"), std::string::npos) << kept;
}

}  // namespace
}  // namespace navfuse::testing
