// Chunk decompression for the bag readers (ROS 1: bz2, lz4 frame; MCAP: lz4 frame, zstd).
// A chunk states its uncompressed size, and a damaged or hostile file can state anything: the
// output grows with what the stream actually produces (from a few times the compressed size,
// doubling, never past the stated size), so a header claiming gigabytes over a few bytes of
// data costs nothing. Output larger than the stated size is an error; smaller is returned as
// produced (the caller decides whether it must match).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "drivers/status.h"

namespace navfuse {

Status DecompressBz2(const uint8_t* src, size_t n, size_t stated_size, std::vector<uint8_t>* out);
Status DecompressLz4Frame(const uint8_t* src, size_t n, size_t stated_size,
                          std::vector<uint8_t>* out);
Status DecompressZstd(const uint8_t* src, size_t n, size_t stated_size, std::vector<uint8_t>* out);

}  // namespace navfuse
