// Small, valid fuzz seeds cut from real recordings (scripts/fuzz.sh). The head of a big MCAP or
// .db3 file is no seed: MCAP keeps its messages in chunks of ~800 kB and a cut SQLite file is
// "malformed", so the readers stop before any message. This keeps the first messages of every
// channel in a file small enough for the fuzzer:
//   make_seeds mcap IN OUT N   Header, schemas, channels and the first N messages per channel
//                              (taken out of uncompressed chunks), then DataEnd and Footer.
//   make_seeds db3 IN OUT N    the same tables with the first N messages per topic.
#include <sqlite3.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

namespace {

constexpr char kMcapMagic[] = "\x89MCAP0\r\n";
constexpr size_t kMcapMagicSize = 8;

uint64_t U64(const std::string& s, size_t p) {
  uint64_t v = 0;
  std::memcpy(&v, s.data() + p, 8);  // little-endian host, as MCAP
  return v;
}
uint32_t U32(const std::string& s, size_t p) {
  uint32_t v = 0;
  std::memcpy(&v, s.data() + p, 4);
  return v;
}
uint16_t U16(const std::string& s, size_t p) {
  uint16_t v = 0;
  std::memcpy(&v, s.data() + p, 2);
  return v;
}

void Record(std::string* out, uint8_t op, const std::string& content) {
  out->push_back(static_cast<char>(op));
  uint64_t n = content.size();
  out->append(reinterpret_cast<const char*>(&n), 8);
  out->append(content);
}

struct McapCut {
  size_t per_channel;
  std::map<uint16_t, size_t> kept;
  std::string out;

  // Copies one record (opcode op, content) unless it is a message past the limit; opens chunks.
  void Take(uint8_t op, const std::string& c) {
    switch (op) {
      case 0x01:  // Header
      case 0x03:  // Schema
      case 0x04:  // Channel
        Record(&out, op, c);
        break;
      case 0x05:  // Message: channel id first
        if (c.size() >= 2 && kept[U16(c, 0)]++ < per_channel) Record(&out, op, c);
        break;
      case 0x06: {  // Chunk: times, sizes, crc, compression, records
        if (c.size() < 32) return;
        uint32_t comp = U32(c, 28);
        if (comp != 0 || c.size() < 32 + 8) return;  // only uncompressed chunks
        uint64_t n = U64(c, 32);
        if (n > c.size() - 40) return;
        Walk(c.substr(40, n));
        break;
      }
      default:
        break;
    }
  }
  void Walk(const std::string& s) {
    size_t p = 0;
    while (p + 9 <= s.size()) {
      uint8_t op = static_cast<uint8_t>(s[p]);
      uint64_t n = U64(s, p + 1);
      if (n > s.size() - p - 9) return;
      Take(op, s.substr(p + 9, n));
      p += 9 + n;
    }
  }
};

int Mcap(const char* in_path, const char* out_path, size_t n) {
  std::ifstream in(in_path, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (s.size() < kMcapMagicSize || s.compare(0, kMcapMagicSize, kMcapMagic) != 0) {
    std::fprintf(stderr, "make_seeds: %s: not MCAP\n", in_path);
    return 1;
  }
  McapCut cut{n, {}, std::string(kMcapMagic, kMcapMagicSize)};
  cut.Walk(s.substr(kMcapMagicSize));
  Record(&cut.out, 0x0F, std::string(4, '\0'));   // DataEnd, no CRC
  Record(&cut.out, 0x02, std::string(20, '\0'));  // Footer, no summary
  cut.out.append(kMcapMagic, kMcapMagicSize);
  std::ofstream(out_path, std::ios::binary) << cut.out;
  return 0;
}

int Db3(const char* in_path, const char* out_path, size_t n) {
  std::remove(out_path);
  sqlite3* db = nullptr;
  if (sqlite3_open(out_path, &db) != SQLITE_OK) return 1;
  std::string sql = "PRAGMA page_size=1024; ATTACH '" + std::string(in_path) + "' AS s;";
  char* err = nullptr;
  auto exec = [&](const std::string& q) {
    if (sqlite3_exec(db, q.c_str(), nullptr, nullptr, &err) == SQLITE_OK) return true;
    std::fprintf(stderr, "make_seeds: %s: %s\n", in_path, err ? err : "?");
    sqlite3_free(err);
    return false;
  };
  bool ok = exec(sql);
  // The tables and indexes as they are, then every row but of messages, then some of those.
  std::string create, copy;
  sqlite3_stmt* st = nullptr;
  if (ok && sqlite3_prepare_v2(db,
                               "SELECT type, name, sql FROM s.sqlite_master WHERE sql NOT NULL "
                               "AND name NOT LIKE 'sqlite_%'",
                               -1, &st, nullptr) == SQLITE_OK) {
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::string type = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
      std::string name = reinterpret_cast<const char*>(sqlite3_column_text(st, 1));
      create += reinterpret_cast<const char*>(sqlite3_column_text(st, 2));
      create += ";";
      if (type == "table" && name != "messages")
        copy += "INSERT INTO main." + name + " SELECT * FROM s." + name + ";";
    }
    sqlite3_finalize(st);
  }
  ok = ok && exec(create) && exec(copy) &&
       exec(
           "INSERT INTO main.messages SELECT m.* FROM s.messages m WHERE m.id IN (SELECT id "
           "FROM s.messages WHERE topic_id = m.topic_id ORDER BY id LIMIT " +
           std::to_string(n) + ")");
  sqlite3_close(db);
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: make_seeds mcap|db3 IN OUT N\n");
    return 2;
  }
  size_t n = std::stoul(argv[4]);
  if (std::strcmp(argv[1], "mcap") == 0) return Mcap(argv[2], argv[3], n);
  if (std::strcmp(argv[1], "db3") == 0) return Db3(argv[2], argv[3], n);
  std::fprintf(stderr, "make_seeds: unknown kind %s\n", argv[1]);
  return 2;
}
