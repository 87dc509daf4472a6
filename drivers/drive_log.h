// The navfuse drive log (DESIGN.md): text, one received sentence per line in arrival order,
//   "# navfuse drive log 1"
//   "<unix seconds>.<9 digits> <stream> <sentence as received>"
// Header comments say where the data came from and whether lines were re-encoded. Rejected
// records that had no sentence of their own are kept as "# rejected <source>:<line>: <reason>"
// so that an import loses nothing and `info` counts the same rejects.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "drivers/drive.h"
#include "drivers/status.h"

namespace navfuse {

constexpr std::string_view kDriveLogMagic = "# navfuse drive log 1";

// "1711303183.227360000"
std::string FormatTimeNs(int64_t t_ns);
// Parses "1711303183.22736" (any number of decimals, up to 9 kept); false on bad text.
bool ParseTimeNs(std::string_view text, int64_t* t_ns);

// Writes the whole drive (its lines, and its sourceless rejects as comments).
Status WriteDriveLog(const Drive& drive, const std::string& path);

// Appends lines as they arrive (for `record`): each line flushed when written, fsync'ed at most
// once per fsync_interval_s (and on Close), so a crash loses at most that much.
class DriveLogWriter {
 public:
  DriveLogWriter() = default;
  ~DriveLogWriter();
  DriveLogWriter(const DriveLogWriter&) = delete;
  DriveLogWriter& operator=(const DriveLogWriter&) = delete;

  Status Open(const std::string& path, std::string_view header_comment = {},
              double fsync_interval_s = 1.0);
  Status Append(int64_t t_ns, Stream stream, std::string_view text);
  Status Comment(std::string_view text);  // "# text"
  Status Sync();
  Status Close();
  bool is_open() const { return file_ != nullptr; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  double fsync_interval_s_ = 1.0;
  double last_sync_s_ = 0;
};

}  // namespace navfuse
