#include "drivers/pending_read.h"

#include <utility>

namespace navfuse {

PendingRead::PendingRead()
    : drive_(std::make_unique<Drive>()), builder_(std::make_unique<DriveBuilder>(drive_.get())) {}

PendingRead::PendingRead(const PendingRead& other)
    : drive_(std::make_unique<Drive>(*other.drive_)),
      builder_(std::make_unique<DriveBuilder>(*other.builder_, drive_.get())) {}

bool PendingRead::Append(PendingRead&& later) {
  return builder_->Append(std::move(*later.builder_), std::move(*later.drive_));
}

Drive PendingRead::Finish() && {
  builder_->Finish();
  return std::move(*drive_);
}

}  // namespace navfuse
