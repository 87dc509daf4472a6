// VnymrMemo: EncodeVnymrAndSample's results by record, shared by a read and its copies.
// Grouping finishes a copy of each file's read for the file alone, then the joined recording
// from the original, so every numeric IMU record was encoded twice. With the memo the second
// Finish takes the sentence of a record (file, line) whose values are bit for bit those encoded
// the first time, and encodes only what differs (a magnetometer joined from another file).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <utility>

#include "drivers/sentences.h"

namespace navfuse {

class VnymrMemo {
 public:
  // Line -> the values encoded and their encoding, for one file.
  using FileTable = std::unordered_map<int64_t, std::pair<ImuSample, EncodedVnymr>>;

  // The records of `file` kept so far, or nullptr.
  const FileTable* Find(const std::string& file) const;
  // The table to keep the records of `file` in.
  FileTable* Table(const std::string& file) { return &by_file_[file]; }

 private:
  std::map<std::string, FileTable> by_file_;
};

// EncodeVnymrAndSample(s) for the record at `line`: taken from `found` when it holds that line
// encoded from the same values (every double bit for bit), else encoded; kept in `keep` when
// given.
EncodedVnymr EncodeVnymrOnce(const ImuSample& s, int64_t line, const VnymrMemo::FileTable* found,
                             VnymrMemo::FileTable* keep);

}  // namespace navfuse
