// PendingRead: what a DriveBuilder holds before Finish, with the drive it fills. Grouping reads
// each file once into one of these; a recording of several files is then built by appending
// their reads in order and finishing once, which gives the drive that reading the files one
// after the other gives (Finish's cross-stream repairs, such as RMC merged into GGA by fix time
// and magnetometer messages joined to IMU messages, see every file).
#pragma once

#include <memory>

#include "drivers/drive.h"
#include "drivers/drive_builder.h"

namespace navfuse {

class PendingRead {
 public:
  PendingRead();
  PendingRead(const PendingRead& other);  // a deep copy
  PendingRead(PendingRead&&) = default;
  PendingRead& operator=(const PendingRead&) = delete;
  PendingRead& operator=(PendingRead&&) = default;

  DriveBuilder* builder() { return builder_.get(); }
  Drive* drive() { return drive_.get(); }

  // later's records after this one's (see DriveBuilder::Append); false, with nothing changed,
  // when both hold the same file.
  bool Append(PendingRead&& later);

  // The finished drive; this read is spent.
  Drive Finish() &&;

 private:
  std::unique_ptr<Drive> drive_;  // on the heap: builder_ points at it
  std::unique_ptr<DriveBuilder> builder_;
};

}  // namespace navfuse
