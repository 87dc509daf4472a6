// ROS 2 bags in sqlite3 storage (.db3): tables topics(id, name, type, serialization_format, ...)
// and messages(id, topic_id, timestamp, data). The file stores no message definitions, so the
// types come from .msg files (MsgFiles: --msg-path, beside the bag, a workspace above it) and
// then from MsgRegistry::AddKnownTypes() (standard types and the custom layouts seen in the
// datasets); metadata.yaml beside the file may name a topic's type differently (the shrirag10
// bag's topics table says imu_interfaces/msg/IMUmsg, its metadata.yaml imu_msgs/msg/IMUmsg), so
// both names are tried. A type with no definition is read by the raw sentences its messages
// carry (RawSentenceTopic).
#include <sqlite3.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "drivers/field_picker.h"
#include "drivers/msg_files.h"
#include "drivers/raw_sentences.h"
#include "drivers/readers.h"
#include "drivers/ros_message.h"

namespace navfuse {
namespace {

// After this many undecodable messages with none decoded, the topic's layout is not the one we
// know: say so once instead of rejecting every message.
constexpr int kMaxLeadingDecodeFailures = 10;

std::string NormaliseType(std::string type) {
  size_t pos = type.find("/msg/");
  if (pos != std::string::npos) type.erase(pos, 4);
  return type;
}

// Decodes the messages of one topic and hands them to a FieldPicker built from the first
// message's field names (rebuilt if a later message flattens differently, e.g. a sequence of
// another length). When the first messages do not decode (a definition from a file or a
// built-in guess that does not match the recording), the topic is read by its raw sentences
// instead, those first messages included.
class TopicSink {
 public:
  TopicSink(std::string source, std::string topic, std::string type_name, const MsgRegistry* reg,
            const MsgType* type)
      : source_(std::move(source)),
        topic_(std::move(topic)),
        type_name_(std::move(type_name)),
        reg_(reg),
        type_(type) {}

  void Add(const uint8_t* data, size_t size, int64_t fallback_t_ns, int64_t line,
           DriveBuilder* out) {
    if (raw_) return raw_->Add(data, size, fallback_t_ns, line, out);
    if (disabled_) return;
    const SourceRef where{source_ + " " + topic_, line};
    Status st = DecodeCdr(*reg_, *type_, data, size, &msg_);
    if (!st.ok()) {
      if (decoded_ > 0) return out->Reject(where, "CDR decode failed: " + st.message());
      leading_failures_.push_back(
          {std::vector<uint8_t>(data, data + size), fallback_t_ns, line, st.message()});
      if (leading_failures_.size() >= kMaxLeadingDecodeFailures) ReadRawSentences(out);
      return;
    }
    if (decoded_ == 0) RejectLeadingFailures(out);
    ++decoded_;
    if (!picker_ || msg_.names != picker_names_) {
      picker_names_ = msg_.names;
      picker_ = std::make_unique<FieldPicker>(picker_names_, topic_ + " " + type_name_);
      if (picker_->kind() == FieldPicker::Kind::kNothing) {
        if (added_ == 0) {
          out->Note(source_ + ": topic " + topic_ + " (" + type_name_ +
                    ") holds no VN-100 or GPS fields; skipped");
          disabled_ = true;
        } else {
          out->Reject(where, "message fields changed and hold no VN-100 or GPS data");
        }
        picker_.reset();
        return;
      }
    }
    picker_->Add(msg_.values, fallback_t_ns, where, out);
    ++added_;
  }

  // Call after the last message.
  void Finish(DriveBuilder* out) {
    if (!leading_failures_.empty()) ReadRawSentences(out);  // none decoded
    if (raw_) raw_->Finish(out);
  }

  size_t added() const { return added_ + (raw_ ? raw_->sentences() : 0); }
  const RawSentenceTopic* raw() const { return raw_.get(); }

 private:
  struct Failed {
    std::vector<uint8_t> data;
    int64_t t_ns;
    int64_t line;
    std::string error;
  };

  void ReadRawSentences(DriveBuilder* out) {
    raw_ = std::make_unique<RawSentenceTopic>(
        source_, topic_, type_name_,
        "does not decode with its definition (the first " +
            std::to_string(leading_failures_.size()) +
            " messages: " + leading_failures_.front().error + ")",
        "give the .msg folder of the recording's own definition with --msg-path");
    for (const Failed& f : leading_failures_)
      raw_->Add(f.data.data(), f.data.size(), f.t_ns, f.line, out);
    leading_failures_.clear();
  }

  void RejectLeadingFailures(DriveBuilder* out) {
    for (const Failed& f : leading_failures_)
      out->Reject(SourceRef{source_ + " " + topic_, f.line}, "CDR decode failed: " + f.error);
    leading_failures_.clear();
  }

  std::string source_, topic_, type_name_;
  const MsgRegistry* reg_;
  const MsgType* type_;
  FlatMessage msg_;
  std::vector<std::string> picker_names_;
  std::unique_ptr<FieldPicker> picker_;
  bool disabled_ = false;
  std::vector<Failed> leading_failures_;  // while none has decoded
  std::unique_ptr<RawSentenceTopic> raw_;
  size_t decoded_ = 0, added_ = 0;
};

// topic name -> type, from the metadata.yaml beside the .db3 (empty if there is none). A line
// scan is enough: the file is written by rosbag2, "name:" precedes "type:" in each topic.
std::map<std::string, std::string> MetadataTypes(const std::string& db3_path) {
  std::map<std::string, std::string> types;
  std::filesystem::path yaml = std::filesystem::path(db3_path).parent_path() / "metadata.yaml";
  std::ifstream in(yaml);
  if (!in) return types;
  std::string line, name;
  auto value_of = [](const std::string& l, size_t key_end) {
    std::string v = l.substr(key_end);
    size_t b = v.find_first_not_of(" \t\"'");
    size_t e = v.find_last_not_of(" \t\r\"'");
    return b == std::string::npos ? std::string() : v.substr(b, e - b + 1);
  };
  while (std::getline(in, line)) {
    size_t b = line.find_first_not_of(" \t-");
    if (b == std::string::npos) continue;
    if (line.compare(b, 5, "name:") == 0) {
      name = value_of(line, b + 5);
    } else if (line.compare(b, 5, "type:") == 0 && !name.empty()) {
      types[name] = value_of(line, b + 5);
      name.clear();
    }
  }
  return types;
}

// sqlite URIs treat '?', '#' and '%' specially.
std::string UriPath(const std::string& path) {
  std::string abs = std::filesystem::absolute(path).string();
  std::string out;
  for (char c : abs) {
    if (c == '%' || c == '?' || c == '#') {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", static_cast<unsigned char>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
struct StmtFinalizer {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Db = std::unique_ptr<sqlite3, DbCloser>;
using Stmt = std::unique_ptr<sqlite3_stmt, StmtFinalizer>;

// Opens read-only. A bag in a read-only folder (the shared datasets) may not be openable the
// ordinary way (no room for a -shm/-journal file), so immutable=1 is the fallback.
Status OpenDb(const std::string& path, Db* db) {
  std::string last_error;
  for (const char* mode : {"?mode=ro", "?immutable=1"}) {
    sqlite3* raw = nullptr;
    const std::string uri = "file:" + UriPath(path) + mode;
    int rc = sqlite3_open_v2(uri.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    Db candidate(raw);
    if (rc == SQLITE_OK) {
      sqlite3_stmt* s = nullptr;
      rc = sqlite3_prepare_v2(raw, "SELECT count(*) FROM topics", -1, &s, nullptr);
      Stmt probe(s);
      if (rc == SQLITE_OK) rc = sqlite3_step(s);
      if (rc == SQLITE_ROW) {
        *db = std::move(candidate);
        return Status::Ok();
      }
    }
    last_error = raw != nullptr ? sqlite3_errmsg(raw) : "cannot open";
  }
  return Status::Error(path + ": not a ROS 2 sqlite3 bag (" + last_error + ")");
}

std::string ColumnText(sqlite3_stmt* s, int col) {
  const unsigned char* t = sqlite3_column_text(s, col);
  return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
}

struct TopicRow {
  int64_t id = 0;
  std::string name, type, format;
};

Status ReadTopics(sqlite3* db, const std::string& path, std::vector<TopicRow>* rows) {
  sqlite3_stmt* s = nullptr;
  int rc = sqlite3_prepare_v2(db, "SELECT id, name, type, serialization_format FROM topics", -1, &s,
                              nullptr);
  Stmt stmt(s);
  if (rc == SQLITE_OK) {
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      rows->push_back(
          {sqlite3_column_int64(s, 0), ColumnText(s, 1), ColumnText(s, 2), ColumnText(s, 3)});
    }
    if (rc == SQLITE_DONE) return Status::Ok();
  }
  return Status::Error(path + ": cannot read the topics table (" + sqlite3_errmsg(db) + ")");
}

// Topic id -> what reads its messages: a decoder for a type with a definition, a raw-sentence
// scan for one without.
struct Sinks {
  std::map<int64_t, std::unique_ptr<TopicSink>> decoded;
  std::map<int64_t, std::unique_ptr<RawSentenceTopic>> raw;
  std::vector<std::string> skipped;  // "topic (why)" for the error when nothing is read
};

// The type names to try for a topic: the topics table's, then metadata.yaml's.
std::vector<std::string> TypeCandidates(const TopicRow& row,
                                        const std::map<std::string, std::string>& yaml_types) {
  std::vector<std::string> candidates{row.type};
  auto y = yaml_types.find(row.name);
  if (y != yaml_types.end() && y->second != row.type) candidates.push_back(y->second);
  return candidates;
}

// Definitions from .msg files first (the file stores none), then the built-in ones; a sink per
// cdr topic.
Status MakeSinks(const std::string& path, const std::vector<TopicRow>& rows, const MsgFiles& files,
                 MsgRegistry* reg, DriveBuilder* out, Sinks* sinks) {
  const std::map<std::string, std::string> yaml_types = MetadataTypes(path);
  std::map<std::string, std::string> file_of;  // type as named -> .msg file that defined it
  for (const TopicRow& row : rows) {
    if (row.format != "cdr") continue;
    for (const std::string& c : TypeCandidates(row, yaml_types)) {
      std::string file;
      Status st = files.Load(c, reg, &file);
      if (!st.ok()) return st;
      if (!file.empty()) file_of[c] = file;
    }
  }
  reg->AddKnownTypes();
  for (const TopicRow& row : rows) {
    if (row.format != "cdr") {
      out->Note(path + ": topic " + row.name + " (" + row.type + ") is serialized as '" +
                row.format + "', not cdr; skipped");
      sinks->skipped.push_back(row.name + " (" + row.format + ")");
      continue;
    }
    const MsgType* msg_type = nullptr;
    std::string used;
    for (const std::string& c : TypeCandidates(row, yaml_types)) {
      msg_type = reg->Find(NormaliseType(c));
      if (msg_type != nullptr) {
        used = c;
        break;
      }
    }
    if (msg_type == nullptr) {
      sinks->raw[row.id] = std::make_unique<RawSentenceTopic>(
          path, row.name, row.type, NoDefinitionWhy(files.Searched()), kNoDefinitionHint);
      continue;
    }
    auto file = file_of.find(used);
    if (file != file_of.end())
      out->Note(path + ": topic " + row.name + " (" + used + "): definition from " + file->second);
    sinks->decoded[row.id] = std::make_unique<TopicSink>(path, row.name, used, reg, msg_type);
  }
  return Status::Ok();
}

Status ReadMessages(sqlite3* db, const std::string& path, Sinks* sinks, DriveBuilder* out) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT id, topic_id, timestamp, data FROM messages ORDER BY id", -1,
                         &s, nullptr) != SQLITE_OK) {
    return Status::Error(path + ": cannot read the messages table (" + sqlite3_errmsg(db) + ")");
  }
  Stmt stmt(s);
  int rc;
  int64_t last_id = 0;
  while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
    last_id = sqlite3_column_int64(s, 0);
    const int64_t topic = sqlite3_column_int64(s, 1);
    const int64_t t_ns = sqlite3_column_int64(s, 2);
    const uint8_t* blob = static_cast<const uint8_t*>(sqlite3_column_blob(s, 3));
    const size_t n = blob == nullptr ? 0 : size_t(sqlite3_column_bytes(s, 3));
    if (auto it = sinks->decoded.find(topic); it != sinks->decoded.end()) {
      it->second->Add(blob, n, t_ns, last_id, out);
    } else if (auto raw = sinks->raw.find(topic); raw != sinks->raw.end()) {
      raw->second->Add(blob, n, t_ns, last_id, out);
    }
  }
  if (rc != SQLITE_DONE) {
    // A damaged file: keep what was read before the damage.
    out->Reject(SourceRef{path, last_id}, std::string("database read failed after message row ") +
                                              std::to_string(last_id) + ": " + sqlite3_errmsg(db));
  }
  return Status::Ok();
}

}  // namespace

Status ReadRos2Sqlite(const std::string& path, const ReadOptions& options, DriveBuilder* out) {
  uint64_t expected_size = 0;  // from the header; 0 if it does not say
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) return Status::Error(path + ": cannot open");
    unsigned char h[100] = {};
    f.read(reinterpret_cast<char*>(h), sizeof h);
    if (f.gcount() < 16 || std::memcmp(h, "SQLite format 3\0", 16) != 0) {
      return Status::Error(path + ": not an SQLite database (expected a ROS 2 .db3 bag)");
    }
    if (f.gcount() == 100) {
      auto be32 = [&h](int at) {
        return uint32_t(h[at]) << 24 | uint32_t(h[at + 1]) << 16 | uint32_t(h[at + 2]) << 8 |
               h[at + 3];
      };
      uint32_t page_size = uint32_t(h[16]) << 8 | h[17];
      if (page_size == 1) page_size = 65536;
      // The page count at offset 28 is valid when offset 92 repeats the change counter.
      if (be32(92) == be32(24)) expected_size = uint64_t(page_size) * be32(28);
    }
  }
  Db db;
  Status st = OpenDb(path, &db);
  if (!st.ok()) return st;
  out->AddSource(path);
  // sqlite reads a cut-off last page as zeros without complaint; say that data is missing.
  std::error_code ec;
  const uint64_t actual_size = std::filesystem::file_size(path, ec);
  if (!ec && expected_size > 0 && actual_size < expected_size) {
    out->Reject(SourceRef{path, 0}, "file truncated: " + std::to_string(actual_size) +
                                        " bytes of the " + std::to_string(expected_size) +
                                        " its header gives; the messages in the missing part "
                                        "are lost");
  }

  MsgRegistry reg(RosDialect::kRos2);
  const MsgFiles files(path, options.msg_paths);
  std::vector<TopicRow> rows;
  st = ReadTopics(db.get(), path, &rows);
  if (!st.ok()) return st;
  Sinks sinks;
  st = MakeSinks(path, rows, files, &reg, out, &sinks);
  if (!st.ok()) return st;
  if (!sinks.decoded.empty() || !sinks.raw.empty()) {
    st = ReadMessages(db.get(), path, &sinks, out);
    if (!st.ok()) return st;
  }

  size_t added = 0;
  for (const auto& [id, sink] : sinks.decoded) {
    sink->Finish(out);
    added += sink->added();
    if (sink->raw() != nullptr && sink->added() == 0)
      sinks.skipped.push_back(sink->raw()->SkipReason());
  }
  for (const auto& [id, raw] : sinks.raw) {
    raw->Finish(out);
    added += raw->sentences();
    if (raw->sentences() == 0) sinks.skipped.push_back(raw->SkipReason());
  }
  if (added == 0) {
    std::string why = sinks.decoded.empty() && sinks.raw.empty() ? "no topic of a known type"
                                                                 : "no message could be used";
    if (!sinks.skipped.empty()) {
      why += "; skipped:";
      for (const std::string& t : sinks.skipped) why += " " + t;
    }
    return Status::Error(path + ": no IMU or GPS data in this ROS 2 bag (" + why + ")");
  }
  return Status::Ok();
}

}  // namespace navfuse
