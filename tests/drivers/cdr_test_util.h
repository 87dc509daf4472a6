// Test helpers for the ROS 2 readers: a CDR (XCDR1) writer and an MCAP file writer, written
// from the specifications so that tests can build messages and files byte by byte.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace navfuse::testing {

class CdrWriter {
 public:
  explicit CdrWriter(bool little_endian = true) : little_(little_endian) {
    buf_ = {0x00, static_cast<uint8_t>(little_endian ? 0x01 : 0x00), 0x00, 0x00};
  }
  template <typename T>
  CdrWriter& Put(T v) {
    Align(sizeof(T));
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (size_t i = 0; i < sizeof(T); ++i) buf_.push_back(little_ ? b[i] : b[sizeof(T) - 1 - i]);
    return *this;
  }
  CdrWriter& U8(uint8_t v) { return Put(v); }
  CdrWriter& I32(int32_t v) { return Put(v); }
  CdrWriter& U32(uint32_t v) { return Put(v); }
  CdrWriter& F64(double v) { return Put(v); }
  CdrWriter& Str(const std::string& s) {
    U32(static_cast<uint32_t>(s.size() + 1));
    buf_.insert(buf_.end(), s.begin(), s.end());
    buf_.push_back(0);
    return *this;
  }
  // std_msgs/Header (ROS 2).
  CdrWriter& Header(int32_t sec, uint32_t nanosec, const std::string& frame) {
    return I32(sec).U32(nanosec).Str(frame);
  }
  const std::vector<uint8_t>& bytes() const { return buf_; }

 private:
  void Align(size_t n) {
    while ((buf_.size() - 4) % n != 0) buf_.push_back(0);
  }
  bool little_;
  std::vector<uint8_t> buf_;
};

// Appends little-endian records; Finish() adds DataEnd, Footer and the closing magic.
class McapWriter {
 public:
  McapWriter() {
    const char magic[] = "\x89MCAP0\r\n";
    out_.assign(magic, magic + 8);
    std::vector<uint8_t> c;
    Str(&c, "ros2");
    Str(&c, "navfuse test");
    Record(&out_, 0x01, c);
  }
  static void U16(std::vector<uint8_t>* b, uint16_t v) { Le(b, v, 2); }
  static void U32(std::vector<uint8_t>* b, uint32_t v) { Le(b, v, 4); }
  static void U64(std::vector<uint8_t>* b, uint64_t v) { Le(b, v, 8); }
  static void Str(std::vector<uint8_t>* b, const std::string& s) {
    U32(b, static_cast<uint32_t>(s.size()));
    b->insert(b->end(), s.begin(), s.end());
  }
  static void Record(std::vector<uint8_t>* b, uint8_t op, const std::vector<uint8_t>& content) {
    b->push_back(op);
    U64(b, content.size());
    b->insert(b->end(), content.begin(), content.end());
  }
  static std::vector<uint8_t> Schema(uint16_t id, const std::string& name,
                                     const std::string& text) {
    std::vector<uint8_t> c, r;
    U16(&c, id);
    Str(&c, name);
    Str(&c, "ros2msg");
    Str(&c, text);
    Record(&r, 0x03, c);
    return r;
  }
  static std::vector<uint8_t> Channel(uint16_t id, uint16_t schema_id, const std::string& topic) {
    std::vector<uint8_t> c, r;
    U16(&c, id);
    U16(&c, schema_id);
    Str(&c, topic);
    Str(&c, "cdr");
    U32(&c, 0);  // empty metadata map
    Record(&r, 0x04, c);
    return r;
  }
  static std::vector<uint8_t> Message(uint16_t channel, uint32_t seq, uint64_t log_time_ns,
                                      const std::vector<uint8_t>& data) {
    std::vector<uint8_t> c, r;
    U16(&c, channel);
    U32(&c, seq);
    U64(&c, log_time_ns);
    U64(&c, log_time_ns);
    c.insert(c.end(), data.begin(), data.end());
    Record(&r, 0x05, c);
    return r;
  }
  // records: the uncompressed inner records; compressed: them as stored (== records for "").
  static std::vector<uint8_t> Chunk(const std::vector<uint8_t>& records,
                                    const std::string& compression,
                                    const std::vector<uint8_t>& compressed, uint32_t crc) {
    std::vector<uint8_t> c, r;
    U64(&c, 0);
    U64(&c, 0);
    U64(&c, records.size());
    U32(&c, crc);
    Str(&c, compression);
    U64(&c, compressed.size());
    c.insert(c.end(), compressed.begin(), compressed.end());
    Record(&r, 0x06, c);
    return r;
  }
  void Append(const std::vector<uint8_t>& records) {
    out_.insert(out_.end(), records.begin(), records.end());
  }
  std::vector<uint8_t> Finish() {
    std::vector<uint8_t> f = out_, c;
    U32(&c, 0);
    Record(&f, 0x0F, c);  // DataEnd
    std::vector<uint8_t> footer;
    U64(&footer, 0);
    U64(&footer, 0);
    U32(&footer, 0);
    Record(&f, 0x02, footer);
    const char magic[] = "\x89MCAP0\r\n";
    f.insert(f.end(), magic, magic + 8);
    return f;
  }

 private:
  static void Le(std::vector<uint8_t>* b, uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b->push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::vector<uint8_t> out_;
};

// CRC-32 (IEEE) as MCAP uses it.
inline uint32_t TestCrc32(const std::vector<uint8_t>& d) {
  uint32_t c = 0xFFFFFFFFu;
  for (uint8_t byte : d) {
    c ^= byte;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

// "$VNYMR,...*CS" / "$GPGGA,...*CS" with a correct checksum.
inline std::string WithChecksum(const std::string& body) {
  uint8_t cs = 0;
  for (char c : body) cs ^= static_cast<uint8_t>(c);
  char buf[8];
  std::snprintf(buf, sizeof buf, "*%02X", cs);
  return "$" + body + buf;
}

}  // namespace navfuse::testing
