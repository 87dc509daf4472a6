// Chunk decompression: round trips through each codec, the stated size enforced both ways,
// cut streams refused, and a stated size of gigabytes over a few bytes costing no memory.
#include "drivers/decompress.h"

#include <bzlib.h>
#include <gtest/gtest.h>
#include <lz4frame.h>
#include <sys/resource.h>
#include <zstd.h>

#include <functional>
#include <string>
#include <vector>

namespace navfuse {
namespace {

using Decompressor = std::function<Status(const uint8_t*, size_t, size_t, std::vector<uint8_t>*)>;

std::vector<uint8_t> Payload() {
  // Sensor-like text: compresses, but not to nothing.
  std::string s;
  for (int i = 0; i < 20000; ++i)
    s += "$VNYMR,+" + std::to_string(100 + i % 257) + ".123,-000.5," + std::to_string(i) + "\n";
  return std::vector<uint8_t>(s.begin(), s.end());
}

std::vector<uint8_t> Bz2(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out(in.size() + in.size() / 100 + 600);
  unsigned int n = static_cast<unsigned int>(out.size());
  EXPECT_EQ(BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &n,
                                     const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                                     static_cast<unsigned int>(in.size()), 9, 0, 0),
            BZ_OK);
  out.resize(n);
  return out;
}

std::vector<uint8_t> Lz4(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out(LZ4F_compressFrameBound(in.size(), nullptr));
  const size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
  EXPECT_FALSE(LZ4F_isError(n));
  out.resize(n);
  return out;
}

std::vector<uint8_t> Zstd(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out(ZSTD_compressBound(in.size()));
  const size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
  EXPECT_FALSE(ZSTD_isError(n));
  out.resize(n);
  return out;
}

struct Codec {
  const char* name;
  std::function<std::vector<uint8_t>(const std::vector<uint8_t>&)> compress;
  Decompressor decompress;
};

std::vector<Codec> Codecs() {
  return {{"bz2", Bz2, DecompressBz2},
          {"lz4", Lz4, DecompressLz4Frame},
          {"zstd", Zstd, DecompressZstd}};
}

TEST(Decompress, RoundTripsAtTheStatedSize) {
  const std::vector<uint8_t> plain = Payload();
  for (const Codec& c : Codecs()) {
    const std::vector<uint8_t> packed = c.compress(plain);
    ASSERT_LT(packed.size() * 3, plain.size()) << c.name;  // more than the first allocation
    std::vector<uint8_t> out;
    const Status st = c.decompress(packed.data(), packed.size(), plain.size(), &out);
    ASSERT_TRUE(st.ok()) << c.name << ": " << st.message();
    EXPECT_EQ(out, plain) << c.name;
  }
}

TEST(Decompress, OutputLargerThanStatedIsAnError) {
  const std::vector<uint8_t> plain = Payload();
  for (const Codec& c : Codecs()) {
    const std::vector<uint8_t> packed = c.compress(plain);
    std::vector<uint8_t> out;
    const Status st = c.decompress(packed.data(), packed.size(), plain.size() - 1, &out);
    ASSERT_FALSE(st.ok()) << c.name;
    EXPECT_NE(st.message().find("larger than its stated size"), std::string::npos)
        << c.name << ": " << st.message();
  }
}

TEST(Decompress, CutStreamIsAnErrorAndKeepsWhatCameOut) {
  const std::vector<uint8_t> plain = Payload();
  for (const Codec& c : Codecs()) {
    const std::vector<uint8_t> packed = c.compress(plain);
    std::vector<uint8_t> out;
    const Status st = c.decompress(packed.data(), packed.size() / 2, plain.size(), &out);
    EXPECT_FALSE(st.ok()) << c.name;
    EXPECT_LT(out.size(), plain.size()) << c.name;
    // What did come out is the start of the data.
    EXPECT_TRUE(std::equal(out.begin(), out.end(), plain.begin())) << c.name;
  }
}

long MaxRssKb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// A chunk header may claim any size. 1.5 GB stated over a few hundred bytes of (valid) stream:
// the output grows with what comes out, so the peak memory barely moves.
TEST(Decompress, HugeStatedSizeCostsOnlyWhatIsProduced) {
  const std::vector<uint8_t> small(1000, 'x');
  const size_t stated = size_t{1500} << 20;
  for (const Codec& c : Codecs()) {
    const std::vector<uint8_t> packed = c.compress(small);
    const long before = MaxRssKb();
    std::vector<uint8_t> out;
    const Status st = c.decompress(packed.data(), packed.size(), stated, &out);
    EXPECT_TRUE(st.ok()) << c.name << ": " << st.message();
    EXPECT_EQ(out.size(), small.size()) << c.name;
    EXPECT_LT(MaxRssKb() - before, 64 * 1024) << c.name;  // < 64 MB more at the peak
  }
}

}  // namespace
}  // namespace navfuse
