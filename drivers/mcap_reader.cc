// MCAP files (ROS 2's default storage since Iron): "\x89MCAP0\r\n", then records of
// opcode (uint8) + content length (uint64 LE) + content, ending with a Footer and the magic again.
// We read the data section linearly: Schema, Channel and Message records, and Chunks holding
// them (uncompressed, lz4 frame or zstd), until DataEnd / Footer. Indexes and the summary
// section are not needed for a full read.
//
// Messages are decoded with the schema the file stores (encoding "ros2msg", the .msg text of
// the type and its dependencies), falling back to .msg files (MsgFiles) and then to navfuse's
// known types when a schema lacks a definition, and to the raw sentences a message carries
// (RawSentenceTopic) when there is none at all. The fallback time of a message is its log_time.
#include <array>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "drivers/decompress.h"
#include "drivers/field_picker.h"
#include "drivers/msg_files.h"
#include "drivers/raw_sentences.h"
#include "drivers/readers.h"
#include "drivers/ros_message.h"

namespace navfuse {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr size_t kMagicSize = 8;
// A chunk claiming to decompress to more than this is corrupt (real chunks are a few MB).
constexpr uint64_t kMaxChunkBytes = uint64_t(1) << 31;
constexpr int kMaxLeadingDecodeFailures = 10;

enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kDataEnd = 0x0F,
};

// CRC-32 (IEEE, as zlib), which MCAP uses for chunk contents.
uint32_t Crc32(const uint8_t* p, size_t n) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Bounds-checked little-endian reads from one record's content.
class Reader {
 public:
  Reader(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  bool U16(uint16_t* v) { return Int(2, v); }
  bool U32(uint32_t* v) { return Int(4, v); }
  bool U64(uint64_t* v) { return Int(8, v); }
  bool String(std::string* s) {
    uint32_t len;
    if (!U32(&len) || len > n_ - pos_) return false;
    s->assign(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return true;
  }
  // uint32-length-prefixed bytes, returned as a view.
  bool Bytes32(const uint8_t** data, size_t* size) {
    uint32_t len;
    if (!U32(&len) || len > n_ - pos_) return false;
    *data = p_ + pos_;
    *size = len;
    pos_ += len;
    return true;
  }
  bool Bytes64(const uint8_t** data, size_t* size) {
    uint64_t len;
    if (!U64(&len) || len > n_ - pos_) return false;
    *data = p_ + pos_;
    *size = static_cast<size_t>(len);
    pos_ += static_cast<size_t>(len);
    return true;
  }
  bool Skip(size_t len) {
    if (len > n_ - pos_) return false;
    pos_ += len;
    return true;
  }
  const uint8_t* rest() const { return p_ + pos_; }
  size_t remaining() const { return n_ - pos_; }

 private:
  template <typename T>
  bool Int(size_t size, T* v) {
    if (n_ - pos_ < size) return false;
    uint64_t x = 0;
    for (size_t i = 0; i < size; ++i) x |= uint64_t(p_[pos_ + i]) << (8 * i);
    pos_ += size;
    *v = static_cast<T>(x);
    return true;
  }
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
};

struct Schema {
  std::string name, encoding;
  std::unique_ptr<MsgRegistry> reg;
  const MsgType* type = nullptr;  // nullptr: not decodable (reason in why)
  std::string why;
};

struct Channel {
  std::string topic, encoding, type_name;
  const MsgRegistry* reg = nullptr;
  const MsgType* type = nullptr;
  bool noted = false;
  bool disabled = false;
  int failures = 0;
  size_t decoded = 0, added = 0;
  int64_t count = 0;  // messages seen on this channel: the message number in a SourceRef
  FlatMessage msg;
  std::vector<std::string> picker_names;
  std::unique_ptr<FieldPicker> picker;
  std::unique_ptr<RawSentenceTopic> raw;  // set for a cdr channel whose type has no definition
};

class McapReader {
 public:
  McapReader(const std::string& path, const std::vector<std::string>& msg_paths, DriveBuilder* out)
      : path_(path), files_(path, msg_paths), out_(out) {}

  Status Read(const std::vector<uint8_t>& file) {
    if (file.size() < kMagicSize || std::memcmp(file.data(), kMagic, kMagicSize) != 0) {
      return Status::Error(path_ + ": not an MCAP file (no \\x89MCAP0 magic)");
    }
    out_->AddSource(path_);
    const bool complete = ReadRecords(file.data(), file.size(), kMagicSize, true);
    if (!msg_file_error_.ok()) return msg_file_error_;
    if (!complete && !truncated_) {
      // Ended without DataEnd/Footer but exactly on a record boundary.
      out_->Reject(SourceRef{path_, 0}, "MCAP file ends at byte " + std::to_string(file.size()) +
                                            " without a footer (truncated?)");
    }
    size_t added = 0;
    for (const auto& [id, ch] : channels_) {
      added += ch.added;
      if (!ch.raw) continue;
      ch.raw->Finish(out_);
      added += ch.raw->sentences();
      if (ch.raw->sentences() == 0) skipped_.push_back(ch.raw->SkipReason());
    }
    if (added == 0) {
      std::string why = channels_.empty() ? "no channels" : "no message could be used";
      if (!skipped_.empty()) {
        why += "; skipped:";
        for (const std::string& s : skipped_) why += " " + s;
      }
      if (truncated_) why += "; " + truncation_;
      return Status::Error(path_ + ": no IMU or GPS data in this MCAP file (" + why + ")");
    }
    return Status::Ok();
  }

 private:
  // Reads the records in [begin, size) of buf (the file, or a decompressed chunk whose byte
  // offsets are reported relative to the chunk at file offset base). Returns true when the
  // data section ended properly (DataEnd or Footer; for chunks: the records ran to the end).
  bool ReadRecords(const uint8_t* buf, size_t size, size_t begin, bool top_level,
                   uint64_t chunk_offset = 0) {
    size_t pos = begin;
    while (pos < size) {
      const size_t record_at = pos;
      if (size - pos < 9) return Truncated(top_level, record_at, chunk_offset);
      const uint8_t op = buf[pos];
      uint64_t len = 0;
      for (int i = 0; i < 8; ++i) len |= uint64_t(buf[pos + 1 + i]) << (8 * i);
      pos += 9;
      if (len > size - pos) return Truncated(top_level, record_at, chunk_offset);
      const uint8_t* content = buf + pos;
      pos += static_cast<size_t>(len);
      switch (op) {
        case kSchema:
          OnSchema(content, len, record_at);
          break;
        case kChannel:
          OnChannel(content, len, record_at);
          break;
        case kMessage:
          OnMessage(content, len, record_at);
          break;
        case kChunk:
          if (top_level) OnChunk(content, len, record_at);
          break;
        case kDataEnd:
        case kFooter:
          if (top_level) return true;
          break;
        default:  // Header, indexes, attachments, metadata, statistics: not needed
          break;
      }
    }
    return !top_level;
  }

  bool Truncated(bool top_level, size_t at, uint64_t chunk_offset) {
    if (top_level) {
      truncated_ = true;
      truncation_ = "file truncated in the record at byte " + std::to_string(at);
      out_->Reject(SourceRef{path_, 0}, "MCAP " + truncation_ + "; the records before it are kept");
    } else {
      out_->Reject(SourceRef{path_, 0}, "MCAP chunk at byte " + std::to_string(chunk_offset) +
                                            " ends inside a record (at byte " + std::to_string(at) +
                                            " of the chunk)");
    }
    return false;
  }

  void Bad(size_t at, const std::string& what) {
    out_->Reject(SourceRef{path_, 0},
                 "MCAP " + what + " record at byte " + std::to_string(at) + " is malformed");
  }

  void OnSchema(const uint8_t* p, size_t n, size_t at) {
    Reader r(p, n);
    uint16_t id;
    Schema s;
    const uint8_t* data;
    size_t data_size;
    if (!r.U16(&id) || !r.String(&s.name) || !r.String(&s.encoding) ||
        !r.Bytes32(&data, &data_size)) {
      return Bad(at, "schema");
    }
    if (schemas_.count(id)) return;  // repeated in the summary or in several chunks
    s.reg = std::make_unique<MsgRegistry>(RosDialect::kRos2);
    std::string type_name = s.name;
    size_t msg = type_name.find("/msg/");
    if (msg != std::string::npos) type_name.erase(msg, 4);
    if (s.encoding == "ros2msg" && data_size > 0) {
      Status st = s.reg->AddDefinition(
          type_name, std::string_view(reinterpret_cast<const char*>(data), data_size));
      if (!st.ok()) s.why = "its schema does not parse (" + st.message() + ")";
    } else if (!s.encoding.empty()) {
      s.why = "schema encoding '" + s.encoding + "' is not supported (only ros2msg)";
    }
    // .msg files, then the known types, fill in what the schema left out (or all of it for a
    // schemaless file).
    std::string file;
    Status loaded = files_.Load(type_name, s.reg.get(), &file);
    if (!loaded.ok() && msg_file_error_.ok()) msg_file_error_ = loaded;
    if (!file.empty()) out_->Note(path_ + ": type " + s.name + ": definition from " + file);
    s.reg->AddKnownTypes();
    s.type = s.reg->Find(type_name);
    if (s.type != nullptr) {
      if (!s.why.empty())
        out_->Note(path_ + ": type " + s.name + ": " + s.why + "; using " +
                   (file.empty() ? "navfuse's known layout" : file) + " instead");
      s.why.clear();
    } else if (s.why.empty()) {
      s.why = "no definition of " + s.name;
    }
    schemas_.emplace(id, std::move(s));
  }

  void OnChannel(const uint8_t* p, size_t n, size_t at) {
    Reader r(p, n);
    uint16_t id, schema_id;
    Channel c;
    if (!r.U16(&id) || !r.U16(&schema_id) || !r.String(&c.topic) || !r.String(&c.encoding)) {
      return Bad(at, "channel");
    }
    if (channels_.count(id)) return;
    std::string why;
    auto s = schemas_.find(schema_id);
    if (c.encoding != "cdr") {
      why = "message encoding '" + c.encoding + "' is not cdr";
    } else if (s == schemas_.end()) {
      why = schema_id == 0 ? "no schema" : "schema " + std::to_string(schema_id) + " not found";
    } else {
      c.type_name = s->second.name;
      if (s->second.type == nullptr) {
        why = s->second.why;
      } else {
        c.reg = s->second.reg.get();
        c.type = s->second.type;
      }
    }
    // A cdr channel whose .msg schema (or its absence) gives no layout: its raw sentences.
    const bool msg_schema =
        s == schemas_.end() || s->second.encoding.empty() || s->second.encoding == "ros2msg";
    if (!why.empty() && c.encoding == "cdr" && msg_schema) {
      // A schema that is there but does not parse: say why before the raw-sentence note.
      if (why.rfind("no definition", 0) != 0) out_->Note(path_ + ": topic " + c.topic + ": " + why);
      c.raw = std::make_unique<RawSentenceTopic>(
          path_, c.topic, c.type_name.empty() ? "(no schema)" : c.type_name,
          NoDefinitionWhy(files_.Searched()), kNoDefinitionHint);
    } else if (!why.empty()) {
      out_->Note(path_ + ": topic " + c.topic +
                 (c.type_name.empty() ? "" : " (" + c.type_name + ")") + ": " + why + "; skipped");
      skipped_.push_back(c.topic);
      c.disabled = true;
    }
    channels_.emplace(id, std::move(c));
  }

  void OnMessage(const uint8_t* p, size_t n, size_t at) {
    Reader r(p, n);
    uint16_t channel_id;
    uint32_t sequence;
    uint64_t log_time, publish_time;
    if (!r.U16(&channel_id) || !r.U32(&sequence) || !r.U64(&log_time) || !r.U64(&publish_time)) {
      return Bad(at, "message");
    }
    auto it = channels_.find(channel_id);
    if (it == channels_.end()) {
      ++orphans_;
      if (orphans_ == 1) {
        out_->Reject(SourceRef{path_, 0}, "MCAP message at byte " + std::to_string(at) +
                                              " refers to unknown channel " +
                                              std::to_string(channel_id));
      }
      return;
    }
    Channel& c = it->second;
    ++c.count;
    if (c.raw) return c.raw->Add(r.rest(), r.remaining(), int64_t(log_time), c.count, out_);
    if (c.disabled) return;
    const SourceRef where{path_ + " " + c.topic, c.count};
    Status st = DecodeCdr(*c.reg, *c.type, r.rest(), r.remaining(), &c.msg);
    if (!st.ok()) {
      out_->Reject(where, "CDR decode failed: " + st.message());
      if (++c.failures >= kMaxLeadingDecodeFailures && c.decoded == 0) {
        out_->Note(path_ + ": topic " + c.topic + " (" + c.type_name + "): the first " +
                   std::to_string(c.failures) + " messages do not decode (" + st.message() +
                   "); topic skipped");
        skipped_.push_back(c.topic);
        c.disabled = true;
      }
      return;
    }
    ++c.decoded;
    if (!c.picker || c.msg.names != c.picker_names) {
      c.picker_names = c.msg.names;
      c.picker = std::make_unique<FieldPicker>(c.picker_names, c.topic + " " + c.type_name);
      if (c.picker->kind() == FieldPicker::Kind::kNothing) {
        if (c.added == 0) {
          out_->Note(path_ + ": topic " + c.topic + " (" + c.type_name +
                     ") holds no VN-100 or GPS fields; skipped");
          skipped_.push_back(c.topic);
          c.disabled = true;
        } else {
          out_->Reject(where, "message fields changed and hold no VN-100 or GPS data");
        }
        c.picker.reset();
        return;
      }
    }
    c.picker->Add(c.msg.values, static_cast<int64_t>(log_time), where, out_);
    ++c.added;
  }

  void OnChunk(const uint8_t* p, size_t n, size_t at) {
    Reader r(p, n);
    uint64_t start_time, end_time, uncompressed_size;
    uint32_t crc;
    std::string compression;
    const uint8_t* records;
    size_t records_size;
    if (!r.U64(&start_time) || !r.U64(&end_time) || !r.U64(&uncompressed_size) || !r.U32(&crc) ||
        !r.String(&compression) || !r.Bytes64(&records, &records_size)) {
      return Bad(at, "chunk");
    }
    const std::string where = "MCAP chunk at byte " + std::to_string(at);
    if (uncompressed_size > kMaxChunkBytes) {
      out_->Reject(SourceRef{path_, 0}, where + " claims " + std::to_string(uncompressed_size) +
                                            " bytes uncompressed; skipped");
      return;
    }
    std::vector<uint8_t> plain;
    const uint8_t* data = records;
    size_t size = records_size;
    if (compression == "lz4" || compression == "zstd") {
      const Status st = compression == "lz4"
                            ? DecompressLz4Frame(records, records_size, uncompressed_size, &plain)
                            : DecompressZstd(records, records_size, uncompressed_size, &plain);
      if (st.ok() && plain.size() != uncompressed_size) {
        out_->Reject(SourceRef{path_, 0}, where + ": " + compression + ": size " +
                                              std::to_string(plain.size()) + " instead of " +
                                              std::to_string(uncompressed_size) + "; skipped");
        return;
      }
      if (!st.ok()) {
        out_->Reject(SourceRef{path_, 0}, where + ": " + st.message() + "; skipped");
        return;
      }
      data = plain.data();
      size = plain.size();
    } else if (!compression.empty()) {
      out_->Reject(SourceRef{path_, 0},
                   where + ": compression '" + compression + "' is not supported; skipped");
      return;
    } else if (records_size != uncompressed_size) {
      out_->Reject(SourceRef{path_, 0}, where + ": holds " + std::to_string(records_size) +
                                            " bytes but says " + std::to_string(uncompressed_size) +
                                            "; skipped");
      return;
    }
    if (crc != 0 && Crc32(data, size) != crc) {
      out_->Reject(SourceRef{path_, 0}, where + ": CRC mismatch; skipped");
      return;
    }
    ReadRecords(data, size, 0, false, at);
  }

  std::string path_;
  MsgFiles files_;
  Status msg_file_error_;  // a .msg file that does not parse: the read's error
  DriveBuilder* out_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<std::string> skipped_;
  size_t orphans_ = 0;
  bool truncated_ = false;
  std::string truncation_;
};

}  // namespace

Status ReadMcap(const std::string& path, const ReadOptions& options, DriveBuilder* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open");
  in.seekg(0, std::ios::end);
  const std::streamoff n = in.tellg();
  if (n < 0) return Status::Error(path + ": cannot read");
  in.seekg(0);
  std::vector<uint8_t> file(static_cast<size_t>(n));
  if (!in.read(reinterpret_cast<char*>(file.data()), n)) {
    return Status::Error(path + ": read error");
  }
  McapReader reader(path, options.msg_paths, out);
  return reader.Read(file);
}

}  // namespace navfuse
