#include "drivers/text_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace navfuse {
namespace {

constexpr size_t kBlockBytes = 1 << 20;

// read() until n bytes, the end of the file or an error; the count read, or -1 on an error
// before any byte.
ssize_t ReadFully(int fd, char* to, size_t n) {
  size_t got = 0;
  while (got < n) {
    ssize_t r = ::read(fd, to + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return got > 0 ? static_cast<ssize_t>(got) : -1;
    if (r == 0) break;
    got += static_cast<size_t>(r);
  }
  return static_cast<ssize_t>(got);
}

}  // namespace

FileLineReader::~FileLineReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool FileLineReader::Open(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) return false;
  struct stat st;
  if (::fstat(fd_, &st) == 0 && st.st_size > 0) file_size_ = static_cast<size_t>(st.st_size);
  buf_.resize(kBlockBytes);
  return true;
}

bool FileLineReader::Fill() {
  if (eof_ || fd_ < 0) return false;
  if (begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);  // a line longer than a block
  ssize_t n = ReadFully(fd_, buf_.data() + end_, buf_.size() - end_);
  if (n <= 0) {
    eof_ = true;
    return false;
  }
  end_ += static_cast<size_t>(n);
  return true;
}

bool FileLineReader::Next(std::string_view* line) {
  while (true) {
    const char* from = buf_.data() + begin_ + scanned_;
    const void* nl = std::memchr(from, '\n', end_ - begin_ - scanned_);
    if (nl) {
      size_t at = static_cast<size_t>(static_cast<const char*>(nl) - buf_.data());
      *line = std::string_view(buf_.data() + begin_, at - begin_);
      begin_ = at + 1;
      scanned_ = 0;
      return true;
    }
    scanned_ = end_ - begin_;
    if (!Fill()) {
      if (begin_ == end_) return false;
      *line = std::string_view(buf_.data() + begin_, end_ - begin_);
      begin_ = end_;
      scanned_ = 0;
      return true;
    }
  }
}

size_t FileLineReader::EstimatedLines() {
  if (end_ == 0) Fill();
  if (end_ == 0) return 0;
  size_t lines = static_cast<size_t>(std::count(buf_.data(), buf_.data() + end_, '\n'));
  if (end_ >= file_size_) return lines + 1;
  return static_cast<size_t>(static_cast<double>(lines + 1) * file_size_ / end_ * 1.02) + 16;
}

bool ReadWholeFile(const std::string& path, std::string* data) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st;
  size_t size = ::fstat(fd, &st) == 0 && st.st_size > 0 ? static_cast<size_t>(st.st_size) : 0;
  // The size is a hint: a file that grows, or a pipe, is read on to its end. A read error ends
  // the data where it happened, as a stream's would.
  data->assign(size + 1, '\0');
  size_t got = 0;
  while (true) {
    ssize_t n = ReadFully(fd, data->data() + got, data->size() - got);
    if (n <= 0) break;
    got += static_cast<size_t>(n);
    if (got < data->size()) break;
    data->resize(data->size() * 2);
  }
  data->resize(got);
  ::close(fd);
  return true;
}

std::vector<std::string_view> SplitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    lines.push_back(text.substr(pos, nl - pos));
    pos = nl + 1;
  }
  return lines;
}

}  // namespace navfuse
