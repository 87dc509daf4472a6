// Reading text files without a copy per line: the lines of a file in blocks (FileLineReader), or a
// whole file in one read (ReadWholeFile). Lines split as std::getline splits them: on '\n', the
// '\n' left out, a last line without '\n' returned, nothing after a final '\n'.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace navfuse {

class FileLineReader {
 public:
  FileLineReader() = default;
  ~FileLineReader();
  FileLineReader(const FileLineReader&) = delete;
  FileLineReader& operator=(const FileLineReader&) = delete;

  // False (errno set) when the file cannot be opened.
  bool Open(const std::string& path);
  // The next line; it stays valid until the next call. False at the end of the file (or on a
  // read error, where std::getline stops too).
  bool Next(std::string_view* line);
  // How many lines the whole file holds, extrapolated from its first block (for reserve()).
  size_t EstimatedLines();

 private:
  // Moves the unread bytes to the front and reads more; false when nothing more came.
  bool Fill();

  int fd_ = -1;
  std::vector<char> buf_;
  size_t begin_ = 0;    // first unread byte
  size_t scanned_ = 0;  // bytes from begin_ on known to hold no '\n'
  size_t end_ = 0;      // end of the bytes read
  size_t file_size_ = 0;
  bool eof_ = false;
};

// The whole file into *data. False (errno set) when it cannot be opened; a read error ends the
// data where it happened.
bool ReadWholeFile(const std::string& path, std::string* data);

// The lines of text held in memory, split as FileLineReader splits a file's.
std::vector<std::string_view> SplitLines(std::string_view text);

}  // namespace navfuse
