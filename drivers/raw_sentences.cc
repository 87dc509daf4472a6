#include "drivers/raw_sentences.h"

#include <cstring>
#include <utility>

namespace navfuse {
namespace {

bool Printable(uint8_t c) { return c >= 0x20 && c <= 0x7E; }
bool Upper(uint8_t c) { return c >= 'A' && c <= 'Z'; }

// Whether a sentence we read starts at p (n bytes left).
bool SentenceStart(const uint8_t* p, size_t n) {
  if (n >= 6 && std::memcmp(p, "$VNYMR", 6) == 0) return true;
  if (n < 6 || p[1] != 'G' || !Upper(p[2])) return false;
  return std::memcmp(p + 3, "GGA", 3) == 0 || std::memcmp(p + 3, "RMC", 3) == 0;
}

}  // namespace

std::vector<std::string_view> FindRawSentences(const uint8_t* data, size_t size) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < size) {
    const void* hit = std::memchr(data + i, '$', size - i);
    if (hit == nullptr) break;
    i = static_cast<size_t>(static_cast<const uint8_t*>(hit) - data);
    if (!SentenceStart(data + i, size - i)) {
      ++i;
      continue;
    }
    size_t end = i + 1;
    while (end < size && Printable(data[end]) && data[end] != '$') ++end;
    size_t trimmed = end;
    while (trimmed > i && data[trimmed - 1] == ' ') --trimmed;
    out.emplace_back(reinterpret_cast<const char*>(data + i), trimmed - i);
    i = end;
  }
  return out;
}

std::string NoDefinitionWhy(const std::string& looked_in) {
  return "has no definition (looked in: " + looked_in + ")";
}

RawSentenceTopic::RawSentenceTopic(std::string source, std::string topic, std::string type,
                                   std::string why, std::string hint)
    : source_(std::move(source)),
      topic_(std::move(topic)),
      type_(std::move(type)),
      why_(std::move(why)),
      hint_(std::move(hint)) {}

void RawSentenceTopic::Add(const uint8_t* data, size_t size, int64_t t_ns, int64_t line,
                           DriveBuilder* out) {
  ++messages_;
  const std::vector<std::string_view> found = FindRawSentences(data, size);
  if (found.empty()) {
    ++without_;
    return;
  }
  const SourceRef where{source_ + " " + topic_, line};
  for (std::string_view s : found) {
    if (first_kind_.empty()) first_kind_ = std::string(s.substr(0, 6));
    out->AddSentence(t_ns, s, where);
    ++sentences_;
  }
}

void RawSentenceTopic::Finish(DriveBuilder* out) const {
  std::string note = source_ + ": topic " + topic_ + ": type " + type_ + " " + why_ + "; ";
  if (sentences_ == 0) {
    note += messages_ == 0 ? "no messages" : "its messages carry no $VNYMR or NMEA string";
    note += "; skipped";
    if (!hint_.empty()) note += " (" + hint_ + ")";
  } else {
    note += "read the " + first_kind_ + " string it carries";
    if (without_ > 0)
      note += " (" + std::to_string(without_) + " of " + std::to_string(messages_) +
              " messages carry none)";
  }
  out->Note(std::move(note));
}

std::string RawSentenceTopic::SkipReason() const {
  return topic_ + " (" + type_ + " " + why_ + ")";
}

}  // namespace navfuse
