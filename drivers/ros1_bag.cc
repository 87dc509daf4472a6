// ROS 1 bag (format 2.0) reader: records, chunks (none / bz2 / lz4), connections with their own
// message definitions, message data decoded and handed to a FieldPicker per connection.
//
// Layout: "#ROSBAG V2.0\n", then records: uint32 header_len, header (uint32 len + "name=value"
// fields), uint32 data_len, data. Ops: 0x03 bag header, 0x05 chunk, 0x07 connection,
// 0x02 message data, 0x04 index data, 0x06 chunk info. Connections are written inside the
// chunks and again in the index section at the end; the index section is missing from a bag
// whose recorder was killed, so the chunks are scanned in order and the index is only used to
// learn connections (and chunk positions) early.
#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <string_view>
#include <utility>
#include <vector>

#include "drivers/decompress.h"
#include "drivers/field_picker.h"
#include "drivers/msg_files.h"
#include "drivers/readers.h"
#include "drivers/ros_message.h"

namespace navfuse {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr size_t kMagicSize = sizeof(kMagic) - 1;
// Larger chunks than this are taken for corrupt sizes (rosbag's default chunk is 768 KiB).
constexpr uint64_t kMaxChunkSize = uint64_t{1} << 30;

enum Op : uint8_t {
  kOpMessageData = 0x02,
  kOpBagHeader = 0x03,
  kOpIndexData = 0x04,
  kOpChunk = 0x05,
  kOpChunkInfo = 0x06,
  kOpConnection = 0x07,
};

uint32_t LoadU32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
uint64_t LoadU64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

using HeaderFields = std::vector<std::pair<std::string_view, std::string_view>>;

// Splits a record header into its name=value fields (values are binary).
bool ParseHeader(const uint8_t* p, size_t n, HeaderFields* fields, std::string* err) {
  fields->clear();
  size_t pos = 0;
  while (pos < n) {
    if (n - pos < 4) {
      *err = "header field length cut short";
      return false;
    }
    uint32_t len = LoadU32(p + pos);
    pos += 4;
    if (len > n - pos) {
      *err = "header field of " + std::to_string(len) + " bytes overruns its header";
      return false;
    }
    std::string_view field(reinterpret_cast<const char*>(p + pos), len);
    pos += len;
    size_t eq = field.find('=');
    if (eq == std::string_view::npos) {
      *err = "header field without '='";
      return false;
    }
    fields->emplace_back(field.substr(0, eq), field.substr(eq + 1));
  }
  return true;
}

const std::string_view* GetField(const HeaderFields& fields, std::string_view name) {
  for (const auto& f : fields)
    if (f.first == name) return &f.second;
  return nullptr;
}

bool GetU32(const HeaderFields& fields, std::string_view name, uint32_t* v) {
  const std::string_view* f = GetField(fields, name);
  if (f == nullptr || f->size() != 4) return false;
  *v = LoadU32(reinterpret_cast<const uint8_t*>(f->data()));
  return true;
}
bool GetU64(const HeaderFields& fields, std::string_view name, uint64_t* v) {
  const std::string_view* f = GetField(fields, name);
  if (f == nullptr || f->size() != 8) return false;
  *v = LoadU64(reinterpret_cast<const uint8_t*>(f->data()));
  return true;
}
bool GetOp(const HeaderFields& fields, uint8_t* op) {
  const std::string_view* f = GetField(fields, "op");
  if (f == nullptr || f->size() != 1) return false;
  *op = static_cast<uint8_t>((*f)[0]);
  return true;
}

// ROS time in a record header (uint32 sec, uint32 nsec) as Unix nanoseconds.
bool GetTimeNs(const HeaderFields& fields, std::string_view name, int64_t* t_ns) {
  const std::string_view* f = GetField(fields, name);
  if (f == nullptr || f->size() != 8) return false;
  const uint8_t* p = reinterpret_cast<const uint8_t*>(f->data());
  *t_ns = static_cast<int64_t>(LoadU32(p)) * 1000000000 + LoadU32(p + 4);
  return true;
}

// Output buffers grow as the data actually decompresses, so that a corrupt "size" field does
// not make us allocate a gigabyte up front.
struct Connection {
  std::string topic;
  std::string type;
  std::unique_ptr<MsgRegistry> registry;
  const MsgType* top = nullptr;
  std::string unusable;  // why messages cannot be decoded, empty if they can
  bool ignored = false;  // log topics
  std::unique_ptr<FieldPicker> picker;
  std::vector<std::string> picker_names;
  FlatMessage flat;  // reused between messages
};

struct TopicTally {
  std::string type;
  size_t messages = 0;
  size_t used = 0;       // handed to a picker that found something
  size_t nothing = 0;    // decoded, nothing recognisable
  size_t undecoded = 0;  // definition missing or message not matching it
  bool ignored = false;
  std::string description;
};

class BagReader {
 public:
  BagReader(const std::string& path, const std::vector<std::string>& msg_paths, DriveBuilder* out)
      : path_(path), files_(path, msg_paths), out_(out) {}

  Status Run() {
    in_.open(path_, std::ios::binary);
    if (!in_) return Status::Error(path_ + ": cannot open");
    in_.seekg(0, std::ios::end);
    file_size_ = static_cast<uint64_t>(in_.tellg());
    in_.seekg(0);
    char magic[kMagicSize] = {};
    in_.read(magic, kMagicSize);
    std::string_view got(magic, static_cast<size_t>(in_.gcount()));
    if (got != std::string_view(kMagic, kMagicSize)) {
      if (got.substr(0, 9) == "#ROSBAG V") {
        std::string version(got.substr(9));
        version = version.substr(0, version.find('\n'));
        return Status::Error(path_ + ": ROS bag version " + version +
                             " is not supported (only 2.0)");
      }
      return Status::Error(path_ + ": not a ROS 1 bag (no '#ROSBAG V2.0' line)");
    }
    ReadIndexSection();
    Status s = ScanRecords();
    if (!s.ok()) return s;
    FlushPending();
    WriteNotes();
    return Status::Ok();
  }

 private:
  struct Record {
    uint64_t offset = 0;       // of the record in the file
    uint64_t data_offset = 0;  // of its data in the file
    std::vector<uint8_t> header;
    std::vector<uint8_t> data;
    HeaderFields fields;
    uint8_t op = 0;
    bool data_cut = false;  // the file ends inside the data
  };
  struct Pending {
    uint32_t conn;
    int64_t t_ns;
    std::vector<uint8_t> data;
  };

  // Reads the record at offset; false with *err when the record's
  // header is unusable. A record
  // whose data runs past the end of the file is returned with data_cut set.
  bool ReadRecord(uint64_t offset, Record* r, std::string* err) {
    r->offset = offset;
    r->data_cut = false;
    uint64_t left = file_size_ - offset;
    uint8_t len4[4];
    if (left < 4 || !ReadAt(offset, len4, 4)) {
      *err = "record header length cut off";
      return false;
    }
    uint32_t header_len = LoadU32(len4);
    if (header_len > left - 4) {
      *err = "record header of " + std::to_string(header_len) + " bytes runs past the end";
      return false;
    }
    r->header.resize(header_len);
    if (!ReadAt(offset + 4, r->header.data(), header_len)) {
      *err = "cannot read record header";
      return false;
    }
    if (!ParseHeader(r->header.data(), header_len, &r->fields, err)) return false;
    if (!GetOp(r->fields, &r->op)) {
      *err = "record header without an op field";
      return false;
    }
    uint64_t after_header = offset + 4 + header_len;
    if (file_size_ - after_header < 4 || !ReadAt(after_header, len4, 4)) {
      *err = "record data length cut off";
      return false;
    }
    uint64_t data_len = LoadU32(len4);
    r->data_offset = after_header + 4;
    uint64_t available = file_size_ - r->data_offset;
    if (data_len > available) {
      r->data_cut = true;
      data_len = available;
    }
    r->data.resize(data_len);
    if (!ReadAt(r->data_offset, r->data.data(), data_len)) {
      *err = "cannot read record data";
      return false;
    }
    return true;
  }

  bool ReadAt(uint64_t offset, uint8_t* p, size_t n) {
    if (n == 0) return true;
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(offset));
    in_.read(reinterpret_cast<char*>(p), static_cast<std::streamsize>(n));
    return static_cast<size_t>(in_.gcount()) == n;
  }

  // Connections and chunk positions from the index section, when the bag was closed properly.
  void ReadIndexSection() {
    Record r;
    std::string err;
    if (!ReadRecord(kMagicSize, &r, &err) || r.op != kOpBagHeader) return;
    uint64_t index_pos = 0;
    if (!GetU64(r.fields, "index_pos", &index_pos)) return;
    index_pos_ = index_pos;
    if (index_pos <= kMagicSize || index_pos >= file_size_) return;
    uint64_t pos = index_pos;
    while (pos < file_size_) {
      if (!ReadRecord(pos, &r, &err) || r.data_cut) break;
      if (r.op == kOpConnection) {
        AddConnection(r.fields, r.data.data(), r.data.size(), r.offset);
      } else if (r.op == kOpChunkInfo) {
        uint64_t chunk_pos = 0;
        if (GetU64(r.fields, "chunk_pos", &chunk_pos)) chunk_positions_.push_back(chunk_pos);
      }
      pos = r.data_offset + r.data.size();
    }
    std::sort(chunk_positions_.begin(), chunk_positions_.end());
  }

  Status ScanRecords() {
    uint64_t pos = kMagicSize;
    Record r;
    while (pos < file_size_) {
      std::string err;
      if (!ReadRecord(pos, &r, &err)) {
        // Resynchronise on the next chunk the index knows of, if any.
        auto next = std::upper_bound(chunk_positions_.begin(), chunk_positions_.end(), pos);
        bool at_end = err.find("cut off") != std::string::npos ||
                      err.find("past the end") != std::string::npos;
        if (messages_seen_ == 0 && next == chunk_positions_.end())
          return Status::Error(path_ + ": " + (at_end ? "truncated" : "corrupt record") +
                               " at byte " + std::to_string(pos) + " before any message (" + err +
                               ")");
        if (at_end) {
          NoteTruncation("record at byte " + std::to_string(pos) + ": " + err);
        } else {
          out_->Reject(SourceRef{path_, 0},
                       "corrupt record at byte offset " + std::to_string(pos) + ": " + err);
        }
        if (next == chunk_positions_.end()) break;
        pos = *next;
        continue;
      }
      uint64_t end = r.data_offset + r.data.size();
      switch (r.op) {
        case kOpChunk:
          ReadChunk(r);
          break;
        case kOpConnection:
          AddConnection(r.fields, r.data.data(), r.data.size(), r.offset);
          break;
        case kOpBagHeader:
          saw_bag_header_ = true;
          break;
        case kOpMessageData:
          if (!r.data_cut) {
            ++messages_seen_;
            HandleMessage(r.fields, r.data.data(), r.data.size(), r.offset);
          }
          break;
        default:  // index data, chunk info, and ops newer than 2.0
          break;
      }
      if (r.data_cut) {
        if (messages_seen_ == 0)
          return Status::Error(path_ + ": truncated at byte " + std::to_string(file_size_) +
                               " before any message (record at byte " + std::to_string(r.offset) +
                               " is cut short)");
        NoteTruncation("record at byte " + std::to_string(r.offset) + " is cut short");
        break;
      }
      pos = end;
    }
    // A cut that falls between records still leaves the index beyond the end.
    if (index_pos_ > file_size_) {
      if (messages_seen_ == 0)
        return Status::Error(path_ + ": truncated at byte " + std::to_string(file_size_) +
                             " before any message (the index should be at byte " +
                             std::to_string(index_pos_) + ")");
      if (!truncation_noted_)
        NoteTruncation("the index should be at byte " + std::to_string(index_pos_));
    }
    if (!saw_bag_header_)
      return Status::Error(path_ + ": truncated at byte " + std::to_string(file_size_) +
                           " before any message (no bag header record)");
    if (messages_seen_ == 0) out_->Note(path_ + ": ROS 1 bag holds no messages");
    return Status::Ok();
  }

  void NoteTruncation(const std::string& detail) {
    truncation_noted_ = true;
    out_->Reject(SourceRef{path_, 0},
                 "bag truncated at byte offset " + std::to_string(file_size_) + ": " + detail);
  }

  void ReadChunk(const Record& r) {
    const std::string_view* compression = GetField(r.fields, "compression");
    uint32_t size = 0;
    std::string where = "chunk at byte " + std::to_string(r.offset);
    if (compression == nullptr || !GetU32(r.fields, "size", &size)) {
      out_->Reject(SourceRef{path_, 0}, where + ": header lacks compression or size");
      return;
    }
    std::vector<uint8_t> plain;
    const uint8_t* data = r.data.data();
    size_t n = r.data.size();
    if (*compression == "none") {
      // A cut chunk is still readable up to the cut.
    } else if (r.data_cut) {
      return;  // a compressed chunk cut short holds nothing we can trust; the caller reports
    } else if (size > kMaxChunkSize) {
      out_->Reject(SourceRef{path_, 0}, where + ": implausible size " + std::to_string(size));
      return;
    } else {
      Status s;
      if (*compression == "bz2") {
        s = DecompressBz2(data, n, size, &plain);
      } else if (*compression == "lz4") {
        s = DecompressLz4Frame(data, n, size, &plain);
      } else {
        s = Status::Error("unknown compression '" + std::string(*compression) + "'");
      }
      if (!s.ok()) {
        out_->Reject(SourceRef{path_, 0}, where + ": " + s.message());
        return;
      }
      data = plain.data();
      n = plain.size();
    }
    ScanChunkRecords(data, n, r, *compression != "none");
  }

  void ScanChunkRecords(const uint8_t* p, size_t n, const Record& chunk, bool compressed) {
    size_t pos = 0;
    HeaderFields fields;
    // Offsets in the file where they mean something, inside the decompressed data otherwise.
    auto where = [&](size_t at) {
      if (!compressed) return "at byte offset " + std::to_string(chunk.data_offset + at);
      return "at byte " + std::to_string(at) + " of the decompressed chunk at byte offset " +
             std::to_string(chunk.offset);
    };
    while (pos < n) {
      std::string err;
      size_t left = n - pos;
      bool ends_short = false;
      uint32_t header_len = 0, data_len = 0;
      if (left < 4) {
        ends_short = true;
      } else {
        header_len = LoadU32(p + pos);
        if (header_len > left - 4 || left - 4 - header_len < 4) {
          ends_short = true;
        } else {
          data_len = LoadU32(p + pos + 4 + header_len);
          if (data_len > left - 8 - header_len) ends_short = true;
        }
      }
      if (ends_short) {
        // In a chunk cut by the end of the file the caller reports the truncation.
        if (!chunk.data_cut)
          out_->Reject(SourceRef{path_, 0},
                       "record inside chunk " + where(pos) + " runs past the end of its chunk");
        return;
      }
      const uint8_t* header = p + pos + 4;
      const uint8_t* data = header + header_len + 4;
      uint8_t op = 0;
      if (!ParseHeader(header, header_len, &fields, &err) || !GetOp(fields, &op)) {
        if (err.empty()) err = "record header without an op field";
        out_->Reject(SourceRef{path_, 0}, "corrupt record inside chunk " + where(pos) + ": " + err);
        return;  // the framing of what follows cannot be trusted
      }
      uint64_t at = compressed ? chunk.offset : chunk.data_offset + pos;
      if (op == kOpConnection) {
        AddConnection(fields, data, data_len, at);
      } else if (op == kOpMessageData) {
        ++messages_seen_;
        HandleMessage(fields, data, data_len, at);
      }
      pos += 8 + size_t{header_len} + data_len;
    }
  }

  void AddConnection(const HeaderFields& fields, const uint8_t* data, size_t n, uint64_t at) {
    uint32_t id = 0;
    const std::string_view* topic = GetField(fields, "topic");
    if (!GetU32(fields, "conn", &id) || topic == nullptr) {
      out_->Reject(SourceRef{path_, 0}, "connection record at byte offset " + std::to_string(at) +
                                            " lacks conn or topic");
      return;
    }
    if (conns_.count(id) != 0) return;
    HeaderFields info;
    std::string err;
    if (!ParseHeader(data, n, &info, &err)) {
      out_->Reject(SourceRef{path_, 0},
                   "connection record at byte offset " + std::to_string(at) + ": " + err);
      return;
    }
    Connection c;
    c.topic = std::string(*topic);
    const std::string_view* type = GetField(info, "type");
    const std::string_view* definition = GetField(info, "message_definition");
    c.type = type != nullptr ? std::string(*type) : std::string();
    TopicTally& tally = Tally(c.topic);
    if (tally.type.empty()) tally.type = c.type;
    c.ignored = c.type == "rosgraph_msgs/Log" || c.topic == "/rosout" || c.topic == "/rosout_agg";
    if (c.ignored) {
      tally.ignored = true;
    } else if (c.type.empty()) {
      c.unusable = "connection has no message type";
    } else {
      c.registry = std::make_unique<MsgRegistry>(RosDialect::kRos1);
      if (definition != nullptr && !definition->empty()) {
        Status s = c.registry->AddDefinition(c.type, *definition);
        if (!s.ok()) out_->Note(path_ + ": topic " + c.topic + ": " + s.message());
      }
      // .msg files, then the known types, fill in what the bag left out (old recorders,
      // hand-written bags).
      std::string file;
      Status loaded = files_.Load(c.type, c.registry.get(), &file);
      if (!loaded.ok()) out_->Note(path_ + ": topic " + c.topic + ": " + loaded.message());
      if (!file.empty()) out_->Note(path_ + ": topic " + c.topic + ": definition from " + file);
      c.registry->AddKnownTypes();
      c.top = c.registry->Find(c.type);
      if (c.top == nullptr)
        c.unusable =
            "no definition of " + c.type + " in the bag (looked in: " + files_.Searched() + ")";
    }
    conns_.emplace(id, std::move(c));
  }

  TopicTally& Tally(const std::string& topic) {
    auto it = tallies_.find(topic);
    if (it == tallies_.end()) {
      topic_order_.push_back(topic);
      it = tallies_.emplace(topic, TopicTally()).first;
    }
    return it->second;
  }

  void HandleMessage(const HeaderFields& fields, const uint8_t* data, size_t n, uint64_t at) {
    uint32_t id = 0;
    int64_t t_ns = 0;
    if (!GetU32(fields, "conn", &id) || !GetTimeNs(fields, "time", &t_ns)) {
      out_->Reject(SourceRef{path_, 0},
                   "message record at byte offset " + std::to_string(at) + " lacks conn or time");
      return;
    }
    auto it = conns_.find(id);
    if (it == conns_.end()) {
      // Its connection record may still come (in the index section, or later in the chunk).
      pending_.push_back(Pending{id, t_ns, std::vector<uint8_t>(data, data + n)});
      return;
    }
    Connection& c = it->second;
    TopicTally& tally = Tally(c.topic);
    int64_t index = static_cast<int64_t>(++tally.messages);
    Decode(c, tally, t_ns, index, data, n);
  }

  void Decode(Connection& c, TopicTally& tally, int64_t t_ns, int64_t index, const uint8_t* data,
              size_t n) {
    if (c.ignored) return;
    SourceRef where{path_ + " " + c.topic, index};
    if (!c.unusable.empty()) {
      ++tally.undecoded;
      if (tally.undecoded == 1) out_->Note(path_ + ": topic " + c.topic + ": " + c.unusable);
      return;
    }
    Status s = DecodeRos1(*c.registry, *c.top, data, n, &c.flat);
    if (!s.ok()) {
      ++tally.undecoded;
      out_->Reject(where, "message does not match its definition (" + c.type + "): " + s.message());
      return;
    }
    if (c.picker == nullptr || c.flat.names != c.picker_names) {
      c.picker = std::make_unique<FieldPicker>(c.flat.names, c.topic + " " + c.type);
      c.picker_names = c.flat.names;
      if (c.picker->kind() != FieldPicker::Kind::kNothing) tally.description = c.picker->Describe();
    }
    if (c.picker->kind() == FieldPicker::Kind::kNothing) {
      ++tally.nothing;
      return;
    }
    ++tally.used;
    c.picker->Add(c.flat.values, t_ns, where, out_);
  }

  void FlushPending() {
    for (Pending& p : pending_) {
      auto it = conns_.find(p.conn);
      if (it == conns_.end()) {
        out_->Reject(SourceRef{path_, 0}, "message for connection " + std::to_string(p.conn) +
                                              " that the bag never defines");
        continue;
      }
      Connection& c = it->second;
      TopicTally& tally = Tally(c.topic);
      int64_t index = static_cast<int64_t>(++tally.messages);
      Decode(c, tally, p.t_ns, index, p.data.data(), p.data.size());
    }
    pending_.clear();
  }

  void WriteNotes() {
    for (const std::string& topic : topic_order_) {
      const TopicTally& t = tallies_[topic];
      std::string head = path_ + ": topic " + topic + " (" + t.type + ")";
      std::string count = std::to_string(t.messages) + (t.messages == 1 ? " message" : " messages");
      if (t.ignored) {
        out_->Note(head + " ignored (" + count + ")");
      } else if (t.used == 0 && t.nothing > 0) {
        out_->Note(head + " ignored: nothing recognisable (" + count + ")");
      } else if (t.used > 0) {
        out_->Note(head + ": " + count + ", " + t.description);
      }
    }
  }

  std::string path_;
  MsgFiles files_;
  DriveBuilder* out_;
  std::ifstream in_;
  uint64_t file_size_ = 0;
  std::map<uint32_t, Connection> conns_;
  std::map<std::string, TopicTally> tallies_;
  std::vector<std::string> topic_order_;
  std::vector<uint64_t> chunk_positions_;
  std::vector<Pending> pending_;
  size_t messages_seen_ = 0;
  uint64_t index_pos_ = 0;  // from the bag header; 0 in a bag that was never closed
  bool truncation_noted_ = false;
  bool saw_bag_header_ = false;
};

}  // namespace

Status ReadRos1Bag(const std::string& path, const ReadOptions& options, DriveBuilder* out) {
  out->AddSource(path);
  BagReader reader(path, options.msg_paths, out);
  return reader.Run();
}

}  // namespace navfuse
