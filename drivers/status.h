// Status: the result of an operation on user input that can fail for reasons of the input
// (a file that cannot be read, a format we do not know). Library code returns it; apps print
// message() as one line and exit non-zero. Programmer errors use CHECK instead.
#pragma once

#include <string>
#include <utility>

namespace navfuse {

class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message)); }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  // One line, naming the file (and line) where there is one.
  const std::string& message() const { return message_; }

 private:
  explicit Status(std::string message) : ok_(false), message_(std::move(message)) {}
  bool ok_ = true;
  std::string message_;
};

}  // namespace navfuse
