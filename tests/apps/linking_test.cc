// The navfuse program starts without HDF5 and the network libraries it would bring (matio is
// linked from its static archives; see the top CMakeLists.txt).
#include <gtest/gtest.h>

#include <string>

#include "tests/test_util.h"

namespace navfuse {
namespace {

TEST(Linking, ProgramLoadsNoHdf5OrCurl) {
  if (!NAVFUSE_MATIO_STATIC) GTEST_SKIP() << "matio's static archives were not found at configure";
  if (!testing::HaveTool("ldd")) GTEST_SKIP() << "ldd not installed";
  std::string out;
  ASSERT_EQ(testing::RunCommand("ldd " + testing::NavfuseBinary(), &out), 0) << out;
  EXPECT_NE(out.find("libc.so"), std::string::npos) << out;
  for (const char* lib : {"libmatio", "libhdf5", "libcurl", "libgnutls", "libkrb5"})
    EXPECT_EQ(out.find(lib), std::string::npos) << lib << " in\n" << out;
}

}  // namespace
}  // namespace navfuse
