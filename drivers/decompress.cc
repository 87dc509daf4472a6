#include "drivers/decompress.h"

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>

namespace navfuse {
namespace {

// Where the output starts: 8x the input (typical ratios of sensor messages are 2-10) or 1 MiB,
// whichever is larger, but never more than the stated size.
size_t InitialCapacity(size_t compressed, size_t stated) {
  return std::min(stated, std::max<size_t>(size_t{1} << 20, compressed * 8));
}

// Makes room for more output: false when the output is already at the stated size.
bool Grow(size_t produced, size_t stated, std::vector<uint8_t>* out) {
  if (produced < out->size()) return true;
  if (out->size() >= stated) return false;
  out->resize(std::min(stated, std::max<size_t>(1, out->size() * 2)));
  return true;
}

}  // namespace

Status DecompressBz2(const uint8_t* src, size_t n, size_t stated, std::vector<uint8_t>* out) {
  out->assign(InitialCapacity(n, stated), 0);
  bz_stream strm;
  std::memset(&strm, 0, sizeof(strm));
  if (BZ2_bzDecompressInit(&strm, 0, 0) != BZ_OK)
    return Status::Error("bz2: cannot start decompression");
  strm.next_in = const_cast<char*>(reinterpret_cast<const char*>(src));
  strm.avail_in = static_cast<unsigned int>(n);
  size_t produced = 0;
  Status result = Status::Ok();
  while (true) {
    if (!Grow(produced, stated, out)) {
      result = Status::Error("bz2 chunk is larger than its stated size");
      break;
    }
    strm.next_out = reinterpret_cast<char*>(out->data() + produced);
    strm.avail_out = static_cast<unsigned int>(out->size() - produced);
    const int rc = BZ2_bzDecompress(&strm);
    produced = out->size() - strm.avail_out;
    if (rc == BZ_STREAM_END) break;
    if (rc != BZ_OK) {
      result =
          Status::Error("bz2 chunk does not decompress (bzip2 error " + std::to_string(rc) + ")");
      break;
    }
    if (strm.avail_in == 0 && strm.avail_out > 0) {
      result = Status::Error("bz2 chunk ends inside its stream");
      break;
    }
  }
  BZ2_bzDecompressEnd(&strm);
  out->resize(produced);
  return result;
}

Status DecompressLz4Frame(const uint8_t* src, size_t n, size_t stated, std::vector<uint8_t>* out) {
  out->assign(InitialCapacity(n, stated), 0);
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
    return Status::Error("lz4: cannot create a decompression context");
  std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> guard(
      ctx, &LZ4F_freeDecompressionContext);
  size_t in_pos = 0, out_pos = 0;
  while (true) {
    if (!Grow(out_pos, stated, out)) {
      out->resize(out_pos);
      return Status::Error("lz4 chunk is larger than its stated size");
    }
    size_t in_size = n - in_pos;
    size_t out_size = out->size() - out_pos;
    const size_t rc =
        LZ4F_decompress(ctx, out->data() + out_pos, &out_size, src + in_pos, &in_size, nullptr);
    if (LZ4F_isError(rc)) {
      out->resize(out_pos);
      return Status::Error(std::string("lz4 chunk does not decompress: ") + LZ4F_getErrorName(rc));
    }
    in_pos += in_size;
    out_pos += out_size;
    if (rc == 0) break;  // frame complete
    if (in_size == 0 && out_size == 0 && out_pos < out->size()) {
      out->resize(out_pos);
      return Status::Error(in_pos >= n ? "lz4 chunk ends inside its frame"
                                       : "lz4 chunk makes no progress");
    }
  }
  out->resize(out_pos);
  return Status::Ok();
}

Status DecompressZstd(const uint8_t* src, size_t n, size_t stated, std::vector<uint8_t>* out) {
  out->assign(InitialCapacity(n, stated), 0);
  std::unique_ptr<ZSTD_DStream, decltype(&ZSTD_freeDStream)> ds(ZSTD_createDStream(),
                                                                &ZSTD_freeDStream);
  if (!ds) return Status::Error("zstd: cannot create a decompression stream");
  ZSTD_inBuffer in{src, n, 0};
  size_t out_pos = 0;
  while (true) {
    if (!Grow(out_pos, stated, out)) {
      out->resize(out_pos);
      return Status::Error("zstd chunk is larger than its stated size");
    }
    ZSTD_outBuffer ob{out->data(), out->size(), out_pos};
    const size_t rc = ZSTD_decompressStream(ds.get(), &ob, &in);
    const bool progressed = ob.pos > out_pos;
    out_pos = ob.pos;
    if (ZSTD_isError(rc)) {
      out->resize(out_pos);
      return Status::Error(std::string("zstd chunk does not decompress: ") + ZSTD_getErrorName(rc));
    }
    if (rc == 0 && in.pos == in.size) break;  // frame(s) complete, input used
    if (in.pos == in.size && !progressed && out_pos < out->size()) {
      out->resize(out_pos);
      return Status::Error("zstd chunk ends inside its frame");
    }
  }
  out->resize(out_pos);
  return Status::Ok();
}

}  // namespace navfuse
