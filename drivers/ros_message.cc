// ROS .msg definition parsing (both dialects) and ROS 1 decoding into flat named fields.
#include "drivers/ros_message.h"

#include <cstring>
#include <limits>
#include <utility>

// ROS 1 serialization is little endian; the decoder copies values as they lie.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "ROS 1 decoding assumes a little-endian host");

namespace navfuse {
namespace {

std::string_view Trim(std::string_view s) {
  size_t b = 0;
  while (b < s.size() && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r' || s[b] == '\n')) ++b;
  size_t e = s.size();
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r' || s[e - 1] == '\n'))
    --e;
  return s.substr(b, e - b);
}

bool IsSeparatorLine(std::string_view line) {
  line = Trim(line);
  if (line.size() < 3) return false;
  for (char c : line)
    if (c != '=') return false;
  return true;
}

bool IsIdentChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// "pkg/msg/Type" -> "pkg/Type"; other names unchanged.
std::string NormaliseTypeName(std::string_view name) {
  size_t first = name.find('/');
  if (first == std::string_view::npos) return std::string(name);
  size_t second = name.find('/', first + 1);
  if (second == std::string_view::npos) return std::string(name);
  std::string_view middle = name.substr(first + 1, second - first - 1);
  if (middle == "msg" || middle == "srv" || middle == "action")
    return std::string(name.substr(0, first + 1)) + std::string(name.substr(second + 1));
  return std::string(name);
}

std::string_view PackageOf(std::string_view full_name) {
  size_t slash = full_name.find('/');
  return slash == std::string_view::npos ? std::string_view() : full_name.substr(0, slash);
}

bool ParseSize(std::string_view s, size_t* out) {
  s = Trim(s);
  if (s.empty() || s.size() > 9) return false;
  size_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<size_t>(c - '0');
  }
  *out = v;
  return true;
}

// Parses one field line (comment already removed, trimmed, non-empty). Returns false with a
// reason on a malformed line; *is_constant set for "TYPE NAME=VALUE".
bool ParseFieldLine(std::string_view line, MsgField* field, bool* is_constant,
                    std::string* reason) {
  *is_constant = false;
  size_t sp = line.find_first_of(" \t");
  if (sp == std::string_view::npos) {
    *reason = "no field name";
    return false;
  }
  std::string_view type = line.substr(0, sp);
  std::string_view rest = Trim(line.substr(sp));
  size_t name_end = 0;
  while (name_end < rest.size() && IsIdentChar(rest[name_end])) ++name_end;
  if (name_end == 0) {
    *reason = "bad field name";
    return false;
  }
  std::string_view after = Trim(rest.substr(name_end));
  if (!after.empty() && after[0] == '=') {
    *is_constant = true;
    return true;
  }
  // Anything else after the name is a ROS 2 default value: not needed for decoding.

  field->array = MsgField::Array::kNone;
  field->fixed_size = 0;
  size_t bracket = type.find('[');
  if (bracket != std::string_view::npos) {
    if (type.back() != ']') {
      *reason = "bad array suffix";
      return false;
    }
    std::string_view inside = type.substr(bracket + 1, type.size() - bracket - 2);
    type = type.substr(0, bracket);
    if (inside.empty() || inside.substr(0, 2) == "<=") {
      if (inside.size() > 2 && !ParseSize(inside.substr(2), &field->fixed_size)) {
        *reason = "bad sequence bound";
        return false;
      }
      field->array = MsgField::Array::kDynamic;
      field->fixed_size = 0;
    } else {
      if (!ParseSize(inside, &field->fixed_size)) {
        *reason = "bad array size";
        return false;
      }
      field->array = MsgField::Array::kFixed;
    }
  }
  // Bounded strings "string<=8" / "wstring<=8" decode like plain strings.
  size_t bound = type.find("<=");
  if (bound != std::string_view::npos) type = type.substr(0, bound);
  if (type.empty()) {
    *reason = "empty type";
    return false;
  }
  field->type = NormaliseTypeName(type);
  field->name = std::string(rest.substr(0, name_end));
  return true;
}

// Removes a '#' comment. String constants may hold '#', but constants are skipped anyway, and a
// field line never has '#' before its comment.
std::string_view StripComment(std::string_view line) {
  size_t hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  return Trim(line);
}

// ---------------------------------------------------------------------------------------------
// ROS 1 decoding.

constexpr int kMaxDepth = 32;
constexpr size_t kMaxFlatFields = 1 << 20;

enum class Prim {
  kNone,
  kBool,
  kI8,
  kU8,
  kI16,
  kU16,
  kI32,
  kU32,
  kI64,
  kU64,
  kF32,
  kF64,
  kString,
  kTime,
  kDuration
};

Prim PrimOf(std::string_view t) {
  if (t == "float64") return Prim::kF64;
  if (t == "float32") return Prim::kF32;
  if (t == "uint32") return Prim::kU32;
  if (t == "int32") return Prim::kI32;
  if (t == "string") return Prim::kString;
  if (t == "uint8" || t == "char") return Prim::kU8;  // ROS 1 char is unsigned
  if (t == "int8" || t == "byte") return Prim::kI8;   // ROS 1 byte is signed
  if (t == "bool") return Prim::kBool;
  if (t == "uint16") return Prim::kU16;
  if (t == "int16") return Prim::kI16;
  if (t == "uint64") return Prim::kU64;
  if (t == "int64") return Prim::kI64;
  if (t == "time") return Prim::kTime;
  if (t == "duration") return Prim::kDuration;
  return Prim::kNone;
}

size_t PrimSize(Prim p) {
  switch (p) {
    case Prim::kBool:
    case Prim::kI8:
    case Prim::kU8:
      return 1;
    case Prim::kI16:
    case Prim::kU16:
      return 2;
    case Prim::kI32:
    case Prim::kU32:
    case Prim::kF32:
      return 4;
    case Prim::kI64:
    case Prim::kU64:
    case Prim::kF64:
    case Prim::kTime:
    case Prim::kDuration:
      return 8;
    case Prim::kString:
      return 4;  // at least the length
    case Prim::kNone:
      return 0;
  }
  return 0;
}

class Ros1Decoder {
 public:
  Ros1Decoder(const MsgRegistry& reg, const uint8_t* data, size_t size, FlatMessage* out)
      : reg_(reg), data_(data), size_(size), out_(out) {}

  Status DecodeTop(const MsgType& type) {
    Status s = DecodeMessage(type, "", 0);
    if (!s.ok()) return s;
    if (pos_ != size_)
      return Status::Error("message has " + std::to_string(size_ - pos_) +
                           " bytes left over after decoding " + type.full_name);
    return Status::Ok();
  }

 private:
  bool Need(size_t n) const { return n <= size_ - pos_; }

  Status Truncated(const std::string& what) const {
    return Status::Error("message truncated at byte " + std::to_string(pos_) + " of " +
                         std::to_string(size_) + " reading " + what);
  }

  template <typename T>
  T Load() {
    T v;
    std::memcpy(&v, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }

  Status Emit(std::string name, FieldValue v) {
    if (out_->names.size() >= kMaxFlatFields)
      return Status::Error("message has more than " + std::to_string(kMaxFlatFields) + " fields");
    out_->names.push_back(std::move(name));
    out_->values.push_back(std::move(v));
    return Status::Ok();
  }

  Status EmitNumber(std::string name, double x) {
    FieldValue v;
    v.number = x;
    return Emit(std::move(name), std::move(v));
  }

  Status EmitText(std::string name, const uint8_t* p, size_t n) {
    FieldValue v;
    v.is_text = true;
    v.text.assign(reinterpret_cast<const char*>(p), n);
    return Emit(std::move(name), std::move(v));
  }

  Status DecodePrim(Prim p, const std::string& name) {
    if (p == Prim::kString) {
      if (!Need(4)) return Truncated(name);
      uint32_t len = Load<uint32_t>();
      if (!Need(len)) return Truncated(name);
      const uint8_t* s = data_ + pos_;
      pos_ += len;
      return EmitText(name, s, len);
    }
    size_t n = PrimSize(p);
    if (!Need(n)) return Truncated(name);
    switch (p) {
      case Prim::kBool:
        return EmitNumber(name, Load<uint8_t>() ? 1.0 : 0.0);
      case Prim::kI8:
        return EmitNumber(name, Load<int8_t>());
      case Prim::kU8:
        return EmitNumber(name, Load<uint8_t>());
      case Prim::kI16:
        return EmitNumber(name, Load<int16_t>());
      case Prim::kU16:
        return EmitNumber(name, Load<uint16_t>());
      case Prim::kI32:
        return EmitNumber(name, Load<int32_t>());
      case Prim::kU32:
        return EmitNumber(name, Load<uint32_t>());
      case Prim::kI64:
        return EmitNumber(name, static_cast<double>(Load<int64_t>()));
      case Prim::kU64:
        return EmitNumber(name, static_cast<double>(Load<uint64_t>()));
      case Prim::kF32:
        return EmitNumber(name, Load<float>());
      case Prim::kF64:
        return EmitNumber(name, Load<double>());
      case Prim::kTime: {
        uint32_t sec = Load<uint32_t>();
        uint32_t nsec = Load<uint32_t>();
        Status s = EmitNumber(name + ".secs", sec);
        if (!s.ok()) return s;
        return EmitNumber(name + ".nsecs", nsec);
      }
      case Prim::kDuration: {
        int32_t sec = Load<int32_t>();
        int32_t nsec = Load<int32_t>();
        Status s = EmitNumber(name + ".secs", sec);
        if (!s.ok()) return s;
        return EmitNumber(name + ".nsecs", nsec);
      }
      default:
        break;
    }
    return Status::Error("internal: bad primitive for " + name);
  }

  Status DecodeField(const MsgField& f, std::string_view package, const std::string& prefix,
                     int depth) {
    std::string name = prefix.empty() ? f.name : prefix + "." + f.name;
    Prim p = PrimOf(f.type);
    const MsgType* sub = nullptr;
    if (p == Prim::kNone) {
      sub = reg_.Find(f.type, package);
      if (sub == nullptr) return Status::Error("unknown type '" + f.type + "' of field " + name);
    }
    if (f.array == MsgField::Array::kNone) {
      if (sub != nullptr) return DecodeMessage(*sub, name, depth + 1);
      return DecodePrim(p, name);
    }
    size_t count = f.fixed_size;
    if (f.array == MsgField::Array::kDynamic) {
      if (!Need(4)) return Truncated(name + " count");
      count = Load<uint32_t>();
    }
    // Byte arrays are blobs or text (a raw sentence), never worth one field per byte.
    if (p == Prim::kU8 || p == Prim::kI8) {
      if (!Need(count)) return Truncated(name);
      const uint8_t* s = data_ + pos_;
      pos_ += count;
      return EmitText(name, s, count);
    }
    // Every element takes at least this many bytes, so a corrupt count fails here, before any
    // allocation or long loop.
    size_t min_elem = sub != nullptr ? MinSize(*sub, depth + 1) : PrimSize(p);
    if (min_elem > 0 && count > (size_ - pos_) / min_elem) return Truncated(name);
    if (min_elem == 0 && count > kMaxFlatFields)
      return Status::Error("array " + name + " has an implausible count " + std::to_string(count));
    for (size_t i = 0; i < count; ++i) {
      std::string elem = name + "[" + std::to_string(i) + "]";
      Status s = sub != nullptr ? DecodeMessage(*sub, elem, depth + 1) : DecodePrim(p, elem);
      if (!s.ok()) return s;
    }
    return Status::Ok();
  }

  Status DecodeMessage(const MsgType& type, const std::string& prefix, int depth) {
    if (depth > kMaxDepth) return Status::Error("types nested too deeply at " + type.full_name);
    std::string_view package = PackageOf(type.full_name);
    for (const MsgField& f : type.fields) {
      Status s = DecodeField(f, package, prefix, depth);
      if (!s.ok()) return s;
    }
    return Status::Ok();
  }

  // Smallest serialized size of a type (strings and dynamic arrays empty).
  size_t MinSize(const MsgType& type, int depth) const {
    if (depth > kMaxDepth) return 0;
    size_t total = 0;
    std::string_view package = PackageOf(type.full_name);
    for (const MsgField& f : type.fields) {
      if (f.array == MsgField::Array::kDynamic) {
        total += 4;
        continue;
      }
      Prim p = PrimOf(f.type);
      size_t one = 0;
      if (p != Prim::kNone) {
        one = PrimSize(p);
      } else if (const MsgType* sub = reg_.Find(f.type, package)) {
        one = MinSize(*sub, depth + 1);
      }
      total += f.array == MsgField::Array::kFixed ? one * f.fixed_size : one;
    }
    return total;
  }

  const MsgRegistry& reg_;
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  FlatMessage* out_;
};

}  // namespace

Status MsgRegistry::AddDefinition(std::string_view top_type, std::string_view text,
                                  std::string_view source) {
  const std::string where =
      source.empty() ? "definition of " + std::string(top_type) : std::string(source);
  std::vector<MsgType> parsed;
  MsgType current;
  current.full_name = NormaliseTypeName(Trim(top_type));
  if (current.full_name.empty()) return Status::Error("message definition without a type name");
  bool expect_msg_line = false;
  size_t line_no = 0;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view raw = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (IsSeparatorLine(raw)) {
      parsed.push_back(std::move(current));
      current = MsgType();
      expect_msg_line = true;
      continue;
    }
    std::string_view line = StripComment(raw);
    if (line.empty()) continue;
    if (expect_msg_line) {
      if (line.substr(0, 4) != "MSG:")
        return Status::Error(where + " line " + std::to_string(line_no) +
                             ": expected 'MSG: pkg/Type' after '==='");
      current.full_name = NormaliseTypeName(Trim(line.substr(4)));
      if (current.full_name.empty())
        return Status::Error(where + " line " + std::to_string(line_no) +
                             ": empty type name after 'MSG:'");
      expect_msg_line = false;
      continue;
    }
    MsgField field;
    bool is_constant = false;
    std::string reason;
    if (!ParseFieldLine(line, &field, &is_constant, &reason))
      return Status::Error(where + " line " + std::to_string(line_no) + ": " + reason + " in '" +
                           std::string(line) + "'");
    if (!is_constant) current.fields.push_back(std::move(field));
  }
  if (expect_msg_line) return Status::Error(where + ": '===' separator without a 'MSG:' section");
  parsed.push_back(std::move(current));

  // The definition given here wins over an earlier (or built-in) one of the same name.
  for (MsgType& t : parsed) {
    bool replaced = false;
    for (MsgType& existing : types_) {
      if (existing.full_name == t.full_name) {
        existing = t;
        replaced = true;
        break;
      }
    }
    if (!replaced) types_.push_back(std::move(t));
  }
  return Status::Ok();
}

void MsgRegistry::AddKnownTypes() {
  for (const KnownRosType& known : KnownRosTypes(dialect_)) {
    // Parse into a scratch registry so that only types not yet defined are taken over.
    MsgRegistry scratch(dialect_);
    if (!scratch.AddDefinition(known.full_name, known.definition).ok()) continue;
    for (MsgType& t : scratch.types_) {
      bool have = false;
      for (const MsgType& existing : types_) {
        if (existing.full_name == t.full_name) {
          have = true;
          break;
        }
      }
      if (!have) types_.push_back(std::move(t));
    }
  }
}

const MsgType* MsgRegistry::Find(std::string_view name, std::string_view context_package) const {
  std::string n = NormaliseTypeName(Trim(name));
  auto exact = [this](std::string_view full) -> const MsgType* {
    for (const MsgType& t : types_)
      if (t.full_name == full) return &t;
    return nullptr;
  };
  if (n.find('/') != std::string::npos) return exact(n);
  if (n == "Header") {
    // ROS 1 gives "Header" one meaning everywhere; a ROS 2 package of our own could differ.
    if (const MsgType* t = exact("std_msgs/Header")) return t;
  }
  if (!context_package.empty()) {
    if (const MsgType* t = exact(std::string(context_package) + "/" + n)) return t;
  }
  // No package to resolve against: accept a unique short-name match.
  const MsgType* found = nullptr;
  for (const MsgType& t : types_) {
    std::string_view full = t.full_name;
    size_t slash = full.rfind('/');
    std::string_view shortname = slash == std::string_view::npos ? full : full.substr(slash + 1);
    if (shortname == n) {
      if (found != nullptr) return nullptr;
      found = &t;
    }
  }
  return found;
}

Status DecodeRos1(const MsgRegistry& reg, const MsgType& type, const uint8_t* data, size_t size,
                  FlatMessage* out) {
  out->names.clear();
  out->values.clear();
  if (data == nullptr && size > 0) return Status::Error("no message data");
  Ros1Decoder decoder(reg, data, size, out);
  return decoder.DecodeTop(type);
}

}  // namespace navfuse
