// CDR (XCDR1, "plain CDR") decoding of ROS 2 messages into flat named fields.
//
// Layout rules followed here (as rmw_fastrtps / rmw_cyclonedds write them):
//   - a 4-byte encapsulation header: 0x00 0x01 little endian, 0x00 0x00 big endian;
//   - every primitive aligned to its own size (1, 2, 4, 8), offsets counted from the byte after
//     the header;
//   - string: uint32 length including the terminating NUL, then the bytes;
//   - sequence (T[] and bounded T[<=N]): uint32 element count, then the elements;
//   - fixed array (T[N]): the elements, no count;
//   - nested messages: their fields in order, no padding of their own.
// Every read is bounds-checked: short or corrupt data gives an error, never a read outside
// [data, data + size).
#include <cstdio>
#include <cstring>
#include <string>

#include "drivers/ros_message.h"

namespace navfuse {
namespace {

// Nesting deeper than this is a definition that refers to itself (directly or not).
constexpr int kMaxDepth = 32;
// A message with more flattened fields than this is not a sensor message we can use; the cap
// keeps a corrupt sequence count from turning into gigabytes of names.
constexpr size_t kMaxFields = 200000;

enum class Prim {
  kNone,
  kBool,
  kInt8,
  kUint8,
  kChar,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
  kString,
  kWString,
};

// The type as written, without a bound ("string<=8" -> "string").
std::string_view BaseType(std::string_view type) {
  size_t lt = type.find('<');
  if (lt != std::string_view::npos) type = type.substr(0, lt);
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.remove_suffix(1);
  return type;
}

Prim PrimOf(std::string_view type) {
  type = BaseType(type);
  if (type == "bool") return Prim::kBool;
  if (type == "byte" || type == "uint8") return Prim::kUint8;
  if (type == "char") return Prim::kChar;
  if (type == "int8") return Prim::kInt8;
  if (type == "int16") return Prim::kInt16;
  if (type == "uint16") return Prim::kUint16;
  if (type == "int32") return Prim::kInt32;
  if (type == "uint32") return Prim::kUint32;
  if (type == "int64") return Prim::kInt64;
  if (type == "uint64") return Prim::kUint64;
  if (type == "float32" || type == "float") return Prim::kFloat32;
  if (type == "float64" || type == "double") return Prim::kFloat64;
  if (type == "string") return Prim::kString;
  if (type == "wstring") return Prim::kWString;
  return Prim::kNone;
}

size_t PrimSize(Prim p) {
  switch (p) {
    case Prim::kBool:
    case Prim::kInt8:
    case Prim::kUint8:
    case Prim::kChar:
      return 1;
    case Prim::kInt16:
    case Prim::kUint16:
      return 2;
    case Prim::kInt32:
    case Prim::kUint32:
    case Prim::kFloat32:
      return 4;
    case Prim::kInt64:
    case Prim::kUint64:
    case Prim::kFloat64:
      return 8;
    default:
      return 0;
  }
}

std::string_view PackageOf(std::string_view full_name) {
  size_t slash = full_name.find('/');
  return slash == std::string_view::npos ? std::string_view() : full_name.substr(0, slash);
}

class CdrDecoder {
 public:
  CdrDecoder(const MsgRegistry& reg, const uint8_t* body, size_t size, bool little_endian,
             FlatMessage* out)
      : reg_(reg), body_(body), size_(size), little_(little_endian), out_(out) {}

  bool DecodeMessage(const MsgType& type, const std::string& prefix, int depth) {
    if (depth > kMaxDepth)
      return Fail("message nesting deeper than " + std::to_string(kMaxDepth) + " in " +
                  type.full_name);
    // rosidl gives a message without fields one uint8 so that it has a size.
    if (type.fields.empty()) {
      uint64_t dummy;
      return ReadRaw(1, &dummy);
    }
    std::string_view pkg = PackageOf(type.full_name);
    for (const MsgField& f : type.fields) {
      const std::string name = prefix.empty() ? f.name : prefix + "." + f.name;
      if (!DecodeField(f, pkg, name, depth)) return false;
    }
    return true;
  }

  size_t position() const { return pos_; }
  const std::string& error() const { return error_; }

 private:
  bool Fail(std::string why) {
    if (error_.empty()) error_ = std::move(why);
    return false;
  }

  bool Align(size_t n) {
    size_t aligned = (pos_ + n - 1) / n * n;
    if (aligned > size_) return Fail("data ends at byte " + std::to_string(size_ + 4));
    pos_ = aligned;
    return true;
  }

  // Reads n bytes (n <= 8) in wire order into a host-order unsigned value.
  bool ReadRaw(size_t n, uint64_t* v) {
    if (!Align(n)) return false;
    if (size_ - pos_ < n) return Fail("data ends at byte " + std::to_string(size_ + 4));
    uint64_t x = 0;
    for (size_t i = 0; i < n; ++i) {
      uint64_t b = body_[pos_ + i];
      x |= little_ ? b << (8 * i) : b << (8 * (n - 1 - i));
    }
    pos_ += n;
    *v = x;
    return true;
  }

  bool ReadU32(uint32_t* v) {
    uint64_t x;
    if (!ReadRaw(4, &x)) return false;
    *v = static_cast<uint32_t>(x);
    return true;
  }

  bool ReadNumber(Prim p, double* v) {
    uint64_t x;
    if (!ReadRaw(PrimSize(p), &x)) return false;
    switch (p) {
      case Prim::kBool:
        *v = x != 0 ? 1.0 : 0.0;
        break;
      case Prim::kInt8:
        *v = static_cast<int8_t>(x);
        break;
      case Prim::kUint8:
      case Prim::kChar:
      case Prim::kUint16:
      case Prim::kUint32:
        *v = static_cast<double>(x);
        break;
      case Prim::kInt16:
        *v = static_cast<int16_t>(x);
        break;
      case Prim::kInt32:
        *v = static_cast<int32_t>(x);
        break;
      case Prim::kInt64:
        *v = static_cast<double>(static_cast<int64_t>(x));
        break;
      case Prim::kUint64:
        *v = static_cast<double>(x);
        break;
      case Prim::kFloat32: {
        uint32_t u = static_cast<uint32_t>(x);
        float f;
        std::memcpy(&f, &u, sizeof f);
        *v = f;
        break;
      }
      case Prim::kFloat64: {
        double d;
        std::memcpy(&d, &x, sizeof d);
        *v = d;
        break;
      }
      default:
        return Fail("internal: not a number type");
    }
    return true;
  }

  bool ReadString(std::string* s) {
    uint32_t len;
    if (!ReadU32(&len)) return false;
    if (len > size_ - pos_) {
      return Fail("string of " + std::to_string(len) + " bytes at byte " +
                  std::to_string(pos_ + 4) + " runs past the end (" + std::to_string(size_ + 4) +
                  " bytes)");
    }
    const char* p = reinterpret_cast<const char*>(body_ + pos_);
    size_t n = len;
    // The length counts the NUL; writers that leave it out are tolerated.
    while (n > 0 && p[n - 1] == '\0') --n;
    s->assign(p, n);
    pos_ += len;
    return true;
  }

  bool Emit(const std::string& name, FieldValue v) {
    if (out_->names.size() >= kMaxFields) {
      return Fail("more than " + std::to_string(kMaxFields) + " fields");
    }
    out_->names.push_back(name);
    out_->values.push_back(std::move(v));
    return true;
  }

  bool EmitNumber(const std::string& name, Prim p) {
    FieldValue v;
    if (!ReadNumber(p, &v.number)) return false;
    return Emit(name, std::move(v));
  }

  bool EmitString(const std::string& name) {
    FieldValue v;
    v.is_text = true;
    if (!ReadString(&v.text)) return false;
    return Emit(name, std::move(v));
  }

  // A byte/char/uint8 array as one text field: raw sentences are sometimes stored this way,
  // and a field per byte would be useless (and huge for blobs).
  bool EmitBytes(const std::string& name, size_t count) {
    if (count > size_ - pos_) {
      return Fail("array of " + std::to_string(count) + " bytes at byte " +
                  std::to_string(pos_ + 4) + " runs past the end");
    }
    FieldValue v;
    v.is_text = true;
    const char* p = reinterpret_cast<const char*>(body_ + pos_);
    size_t n = count;
    while (n > 0 && p[n - 1] == '\0') --n;
    v.text.assign(p, n);
    pos_ += count;
    return Emit(name, std::move(v));
  }

  // One element (not an array) of type `type`, found in package `pkg`.
  bool DecodeOne(std::string_view type, Prim p, std::string_view pkg, const std::string& name,
                 int depth) {
    if (p == Prim::kString) return EmitString(name);
    if (p == Prim::kWString) return Fail("wstring field '" + name + "' is not supported");
    if (p != Prim::kNone) return EmitNumber(name, p);
    const MsgType* sub = reg_.Find(type, pkg);
    if (sub != nullptr) return DecodeMessage(*sub, name, depth + 1);
    // builtin_interfaces are part of every ROS 2 installation; accept them even when the
    // definition text left them out. ROS 1 style time/duration map to the same layout.
    std::string_view base = BaseType(type);
    if (base == "builtin_interfaces/Time" || base == "builtin_interfaces/msg/Time" ||
        base == "builtin_interfaces/Duration" || base == "builtin_interfaces/msg/Duration" ||
        base == "time" || base == "duration") {
      const bool ros2_names = base.find('/') != std::string_view::npos;
      return EmitNumber(name + (ros2_names ? ".sec" : ".secs"), Prim::kInt32) &&
             EmitNumber(name + (ros2_names ? ".nanosec" : ".nsecs"), Prim::kUint32);
    }
    return Fail("unknown type '" + std::string(type) + "' of field '" + name + "'");
  }

  bool DecodeField(const MsgField& f, std::string_view pkg, const std::string& name, int depth) {
    const Prim p = PrimOf(f.type);
    if (f.array == MsgField::Array::kNone) return DecodeOne(f.type, p, pkg, name, depth);

    size_t count = f.fixed_size;
    if (f.array == MsgField::Array::kDynamic) {
      uint32_t n;
      if (!ReadU32(&n)) return false;
      count = n;
    }
    if (p == Prim::kUint8 || p == Prim::kChar) return EmitBytes(name, count);
    // Every element takes at least one byte (a string at least its 4-byte length), so a count
    // beyond the remaining bytes is corrupt; checking it first bounds the work.
    const size_t min_elem = p == Prim::kNone ? 1 : (p == Prim::kString ? 4 : PrimSize(p));
    if (min_elem > 0 && count > (size_ - pos_) / min_elem + 1) {
      return Fail("array '" + name + "' of " + std::to_string(count) + " elements at byte " +
                  std::to_string(pos_ + 4) + " runs past the end (" + std::to_string(size_ + 4) +
                  " bytes)");
    }
    for (size_t i = 0; i < count; ++i) {
      if (!DecodeOne(f.type, p, pkg, name + "[" + std::to_string(i) + "]", depth)) return false;
    }
    return true;
  }

  const MsgRegistry& reg_;
  const uint8_t* body_;
  size_t size_;
  bool little_;
  FlatMessage* out_;
  size_t pos_ = 0;
  std::string error_;
};

}  // namespace

Status DecodeCdr(const MsgRegistry& reg, const MsgType& type, const uint8_t* data, size_t size,
                 FlatMessage* out) {
  out->names.clear();
  out->values.clear();
  if (data == nullptr || size < 4) {
    return Status::Error("CDR message of " + std::to_string(size) +
                         " bytes is shorter than its 4-byte header");
  }
  bool little;
  if (data[0] == 0x00 && data[1] == 0x01) {
    little = true;
  } else if (data[0] == 0x00 && data[1] == 0x00) {
    little = false;
  } else {
    char buf[64];
    std::snprintf(buf, sizeof buf, "unsupported CDR encapsulation 0x%02x%02x", data[0], data[1]);
    return Status::Error(buf);
  }
  CdrDecoder dec(reg, data + 4, size - 4, little, out);
  if (!dec.DecodeMessage(type, "", 0)) {
    out->names.clear();
    out->values.clear();
    return Status::Error(type.full_name + ": " + dec.error());
  }
  // Writers pad the end to a multiple of 4 (or 8); more left over is not checked because some
  // bags append fields a newer definition added.
  return Status::Ok();
}

}  // namespace navfuse
