// ROS 2 bags in sqlite3 storage (.db3): tables topics(id, name, type, serialization_format, ...)
// and messages(id, topic_id, timestamp, data). The file stores no message definitions, so the
// types come from MsgRegistry::AddKnownTypes() (standard types and the custom layouts seen in
// the datasets); metadata.yaml beside the file may name a topic's type differently (the
// shrirag10 bag's topics table says imu_interfaces/msg/IMUmsg, its metadata.yaml
// imu_msgs/msg/IMUmsg), so both names are tried.
#include <sqlite3.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "drivers/field_picker.h"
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
// another length).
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
    if (disabled_) return;
    const SourceRef where{source_ + " " + topic_, line};
    Status st = DecodeCdr(*reg_, *type_, data, size, &msg_);
    if (!st.ok()) {
      out->Reject(where, "CDR decode failed: " + st.message());
      if (++failures_ >= kMaxLeadingDecodeFailures && decoded_ == 0) {
        out->Note(source_ + ": topic " + topic_ + " (" + type_name_ + "): the first " +
                  std::to_string(failures_) + " messages do not decode as the known layout (" +
                  st.message() + "); topic skipped");
        disabled_ = true;
      }
      return;
    }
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

  size_t added() const { return added_; }
  const std::string& topic() const { return topic_; }

 private:
  std::string source_, topic_, type_name_;
  const MsgRegistry* reg_;
  const MsgType* type_;
  FlatMessage msg_;
  std::vector<std::string> picker_names_;
  std::unique_ptr<FieldPicker> picker_;
  bool disabled_ = false;
  int failures_ = 0;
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

}  // namespace

Status ReadRos2Sqlite(const std::string& path, const ReadOptions&, DriveBuilder* out) {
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
  reg.AddKnownTypes();
  const std::map<std::string, std::string> yaml_types = MetadataTypes(path);

  // topic id -> sink; topics we cannot read get a note and no sink.
  std::map<int64_t, std::unique_ptr<TopicSink>> sinks;
  std::vector<std::string> skipped;
  {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db.get(), "SELECT id, name, type, serialization_format FROM topics", -1,
                           &s, nullptr) != SQLITE_OK) {
      return Status::Error(path + ": cannot read the topics table (" + sqlite3_errmsg(db.get()) +
                           ")");
    }
    Stmt stmt(s);
    int rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      const int64_t id = sqlite3_column_int64(s, 0);
      const std::string name = ColumnText(s, 1);
      const std::string type = ColumnText(s, 2);
      const std::string format = ColumnText(s, 3);
      if (format != "cdr") {
        out->Note(path + ": topic " + name + " (" + type + ") is serialized as '" + format +
                  "', not cdr; skipped");
        skipped.push_back(name + " (" + format + ")");
        continue;
      }
      std::vector<std::string> candidates{type};
      auto y = yaml_types.find(name);
      if (y != yaml_types.end() && y->second != type) candidates.push_back(y->second);
      const MsgType* msg_type = nullptr;
      std::string used;
      for (const std::string& c : candidates) {
        msg_type = reg.Find(NormaliseType(c));
        if (msg_type != nullptr) {
          used = c;
          break;
        }
      }
      if (msg_type == nullptr) {
        out->Note(path + ": topic " + name + " has type " + type +
                  ", whose layout navfuse does not know (a .db3 stores no definitions); skipped");
        skipped.push_back(name + " (" + type + ", unknown layout)");
        continue;
      }
      sinks[id] = std::make_unique<TopicSink>(path, name, used, &reg, msg_type);
    }
    if (rc != SQLITE_DONE) {
      return Status::Error(path + ": cannot read the topics table (" + sqlite3_errmsg(db.get()) +
                           ")");
    }
  }

  if (!sinks.empty()) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db.get(),
                           "SELECT id, topic_id, timestamp, data FROM messages ORDER BY id", -1, &s,
                           nullptr) != SQLITE_OK) {
      return Status::Error(path + ": cannot read the messages table (" + sqlite3_errmsg(db.get()) +
                           ")");
    }
    Stmt stmt(s);
    int rc;
    int64_t last_id = 0;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      last_id = sqlite3_column_int64(s, 0);
      auto it = sinks.find(sqlite3_column_int64(s, 1));
      if (it == sinks.end()) continue;
      const int64_t t_ns = sqlite3_column_int64(s, 2);
      const void* blob = sqlite3_column_blob(s, 3);
      const int n = sqlite3_column_bytes(s, 3);
      it->second->Add(static_cast<const uint8_t*>(blob), blob == nullptr ? 0 : size_t(n), t_ns,
                      last_id, out);
    }
    if (rc != SQLITE_DONE) {
      // A damaged file: keep what was read before the damage.
      out->Reject(SourceRef{path, last_id}, std::string("database read failed after message row ") +
                                                std::to_string(last_id) + ": " +
                                                sqlite3_errmsg(db.get()));
    }
  }

  size_t added = 0;
  for (const auto& [id, sink] : sinks) added += sink->added();
  if (added == 0) {
    std::string why = sinks.empty() ? "no topic of a known type" : "no message could be used";
    if (!skipped.empty()) {
      why += "; skipped:";
      for (const std::string& t : skipped) why += " " + t;
    }
    return Status::Error(path + ": no IMU or GPS data in this ROS 2 bag (" + why + ")");
  }
  return Status::Ok();
}

}  // namespace navfuse
