// Test helper for the ROS 2 .db3 reader: writes a bag's topics and messages tables as rosbag2
// does.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <vector>

namespace navfuse::testing {

class Db3Writer {
 public:
  explicit Db3Writer(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK);
    Exec(
        "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
        " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,"
        " timestamp INTEGER NOT NULL, data BLOB NOT NULL);");
  }
  ~Db3Writer() { sqlite3_close(db_); }
  void Topic(int id, const std::string& name, const std::string& type,
             const std::string& format = "cdr") {
    Exec("INSERT INTO topics VALUES(" + std::to_string(id) + ",'" + name + "','" + type + "','" +
         format + "','')");
  }
  void Message(int topic, int64_t t_ns, const std::vector<uint8_t>& data) {
    sqlite3_stmt* s = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db_,
                                 "INSERT INTO messages(topic_id, timestamp, data) "
                                 "VALUES(?,?,?)",
                                 -1, &s, nullptr),
              SQLITE_OK);
    sqlite3_bind_int(s, 1, topic);
    sqlite3_bind_int64(s, 2, t_ns);
    sqlite3_bind_blob(s, 3, data.data(), static_cast<int>(data.size()), SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(s), SQLITE_DONE);
    sqlite3_finalize(s);
  }
  void Exec(const std::string& sql) {
    char* err = nullptr;
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK)
        << (err ? err : "");
    sqlite3_free(err);
  }

 private:
  sqlite3* db_ = nullptr;
};

}  // namespace navfuse::testing
