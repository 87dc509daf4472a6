// Reading messages of a type that has no definition by the sentences they carry as text. The
// course's IMU and GPS messages keep the $VNYMR / $GPGGA line they were decoded from in a string
// field, and a string's bytes lie in a CDR or ROS 1 payload as they are, so the sentence can be
// found without knowing the layout around it. The receive time is then the bag's record time.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/drive_builder.h"

namespace navfuse {

// The $VNYMR, $G?GGA and $G?RMC sentences in data, in order: each from its '$' up to the next
// byte that is not printable ASCII (a string's terminating NUL, a line end) or the next '$'.
std::vector<std::string_view> FindRawSentences(const uint8_t* data, size_t size);

// RawSentenceTopic's why and hint for a type no definition was found for.
std::string NoDefinitionWhy(const std::string& looked_in);
inline constexpr const char* kNoDefinitionHint = "give its .msg folder with --msg-path";

// One topic whose type has no usable definition, read by the sentences its messages carry.
class RawSentenceTopic {
 public:
  // source: the bag file; why: what is wrong with the type, as the note says it ("has no
  // definition (looked in: ...)"); hint: what to do when no sentence is found either.
  RawSentenceTopic(std::string source, std::string topic, std::string type, std::string why,
                   std::string hint);

  // Adds the sentences of one message, received at t_ns; line: the message's number in the bag.
  void Add(const uint8_t* data, size_t size, int64_t t_ns, int64_t line, DriveBuilder* out);
  // The topic's one note: which sentences were read, or that the topic could not be read. Call
  // once after the last message.
  void Finish(DriveBuilder* out) const;

  size_t sentences() const { return sentences_; }
  // "/imu (imu_msg/msg/IMUmsg has no definition (looked in: ...))" for a file's skipped topics.
  std::string SkipReason() const;

 private:
  std::string source_, topic_, type_, why_, hint_;
  std::string first_kind_;  // "$VNYMR", "$GPGGA": the first sentence type found
  size_t messages_ = 0, sentences_ = 0, without_ = 0;
};

}  // namespace navfuse
