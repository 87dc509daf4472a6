// Reader of MATLAB table objects in MAT v5 files (see mat_table.h for the layout). Written from
// the MAT-file format (MathWorks "MAT-File Format", level 5) and the public descriptions of the
// MCOS subsystem data; checked byte by byte on the nu-f22-rahulkumar recordings.
#include "drivers/mat_table.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>

#include "drivers/format.h"

namespace navfuse {
namespace {

// MAT v5 data types (miXXX) and array classes (mxXXX) used here.
constexpr uint32_t kMiInt8 = 1, kMiUint8 = 2, kMiInt16 = 3, kMiUint16 = 4, kMiInt32 = 5,
                   kMiUint32 = 6, kMiSingle = 7, kMiDouble = 9, kMiInt64 = 12, kMiUint64 = 13,
                   kMiMatrix = 14, kMiCompressed = 15, kMiUtf8 = 16, kMiUtf16 = 17, kMiUtf32 = 18;
constexpr int kMxCell = 1, kMxStruct = 2, kMxObject = 3, kMxChar = 4, kMxSparse = 5, kMxDouble = 6,
              kMxUint64 = 15, kMxOpaque = 17;
// First word of the uint32 array that stands for an MCOS object reference.
constexpr uint32_t kObjectRefMagic = 0xDD000000u;
// Property values of kind 1 index the FileWrapper__ cell from this offset (cell 0 is the
// metadata, cell 1 an empty placeholder).
constexpr uint32_t kPropCellOffset = 2;
constexpr double kSecondsPerDay = 86400.0;
// Time zones are whole quarter hours.
constexpr double kZoneStepS = 900.0;
// A date-time column matches Unix header stamps within this, seconds (bag time vs header).
constexpr double kMaxStampSpreadS = 60.0;

uint32_t U32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return uint32_t(u[0]) | uint32_t(u[1]) << 8 | uint32_t(u[2]) << 16 | uint32_t(u[3]) << 24;
}
uint64_t U64(const char* p) { return uint64_t(U32(p)) | uint64_t(U32(p + 4)) << 32; }

size_t TypeSize(uint32_t type) {
  switch (type) {
    case kMiInt8:
    case kMiUint8:
    case kMiUtf8:
      return 1;
    case kMiInt16:
    case kMiUint16:
    case kMiUtf16:
      return 2;
    case kMiInt32:
    case kMiUint32:
    case kMiSingle:
    case kMiUtf32:
      return 4;
    case kMiDouble:
    case kMiInt64:
    case kMiUint64:
      return 8;
    default:
      return 0;
  }
}

// One MAT v5 array (miMATRIX), as far as tables need it.
struct Node {
  int cls = 0;  // mxClass; 0 for an empty element (an empty cell entry)
  std::vector<size_t> dims;
  std::string name;
  uint32_t data_type = 0;  // miXXX of the real part
  std::string data;        // real part, as stored
  bool complex = false;
  std::vector<Node> children;           // cell entries; struct values field by field
  std::vector<std::string> fields;      // struct and object field names
  std::string type_system, class_name;  // opaque objects ("MCOS", "table")

  size_t count() const { return data_type ? data.size() / TypeSize(data_type) : 0; }
  size_t elements() const {  // SIZE_MAX when the product overflows
    size_t n = dims.empty() ? 0 : 1;
    for (size_t d : dims) {
      if (d != 0 && n > SIZE_MAX / d) return SIZE_MAX;
      n *= d;
    }
    return n;
  }
  double Number(size_t i) const {
    const char* p = data.data() + i * TypeSize(data_type);
    switch (data_type) {
      case kMiInt8:
        return static_cast<int8_t>(*p);
      case kMiUint8:
      case kMiUtf8:
        return static_cast<unsigned char>(*p);
      case kMiInt16:
        return static_cast<int16_t>(U32(p) & 0xFFFF);
      case kMiUint16:
      case kMiUtf16:
        return U32(p) & 0xFFFF;
      case kMiInt32:
        return static_cast<int32_t>(U32(p));
      case kMiUint32:
      case kMiUtf32:
        return U32(p);
      case kMiSingle: {
        uint32_t b = U32(p);
        float f;
        std::memcpy(&f, &b, 4);
        return f;
      }
      case kMiDouble: {
        uint64_t b = U64(p);
        double d;
        std::memcpy(&d, &b, 8);
        return d;
      }
      case kMiInt64:
        return static_cast<double>(static_cast<int64_t>(U64(p)));
      case kMiUint64:
        return static_cast<double>(U64(p));
      default:
        return std::nan("");
    }
  }
  uint64_t Word(size_t i) const {
    return data_type == kMiUint64 || data_type == kMiInt64 ? U64(data.data() + i * 8)
                                                           : static_cast<uint64_t>(Number(i));
  }
  std::string Text() const {  // a char array's characters, non-ASCII as '?'
    std::string s;
    for (size_t i = 0; i < count(); ++i) {
      double c = Number(i);
      s.push_back(c >= 0 && c < 128 ? static_cast<char>(c) : '?');
    }
    return s;
  }
  const Node* Field(const std::string& f) const {
    for (size_t i = 0; i < fields.size() && i < children.size(); ++i)
      if (fields[i] == f) return &children[i];
    return nullptr;
  }
};

class Parser {
 public:
  // keep_data false: arrays are checked against the bytes that back them but not copied.
  Parser(const MatTableOptions& options, const std::string& path, bool keep_data = true)
      : options_(options), path_(path), keep_data_(keep_data) {}
  const std::string& error() const { return error_; }

  // The data elements of a stream: type and contents, compressed ones inflated.
  bool Next(std::string_view buf, size_t* pos, uint32_t* type, std::string* owned,
            std::string_view* data) {
    if (*pos + 8 > buf.size()) return false;
    const char* p = buf.data() + *pos;
    uint32_t tag = U32(p);
    if (tag >> 16) {  // small element: type and size in one word, data in the next
      uint32_t n = tag >> 16;
      if (n > 4) return Fail("bad small data element");
      *type = tag & 0xFFFF;
      *data = buf.substr(*pos + 4, n);
      *pos += 8;
      return true;
    }
    *type = tag;
    size_t n = U32(p + 4);
    if (n > buf.size() - *pos - 8) return Fail("data element runs past its end");
    *data = buf.substr(*pos + 8, n);
    if (*type == kMiCompressed) {
      *pos += 8 + n;
      if (!Inflate(*data, owned)) return false;
      if (owned->size() < 8) return Fail("empty compressed element");
      *type = U32(owned->data());
      size_t m = U32(owned->data() + 4);
      if (m > owned->size() - 8) return Fail("compressed element runs past its end");
      *data = std::string_view(*owned).substr(8, m);
      return true;
    }
    *pos = std::min(buf.size(), *pos + 8 + (n + 7) / 8 * 8);
    return true;
  }

  bool Matrix(std::string_view d, int depth, Node* out) {
    if (depth > options_.max_depth) return Fail("arrays nested too deeply");
    if (d.empty()) return true;  // an empty cell entry
    size_t pos = 0;
    uint32_t type = 0;
    std::string owned;
    std::string_view e;
    auto next = [&](uint32_t want_a, uint32_t want_b = 0) {
      if (!Next(d, &pos, &type, &owned, &e))
        return error_.empty() ? Fail("array too short") : false;
      if (type != want_a && type != want_b) return Fail("unexpected data element in an array");
      return true;
    };
    if (!next(kMiUint32) || e.size() < 8) return Fail("array without flags");
    const uint32_t flags = U32(e.data());
    out->cls = flags & 0xFF;
    out->complex = flags & 0x800;
    if (out->cls == kMxOpaque) {
      if (!next(kMiInt8)) return false;
      out->name = std::string(e);
      if (!next(kMiInt8)) return false;
      out->type_system = std::string(e);
      if (!next(kMiInt8)) return false;
      out->class_name = std::string(e);
      out->children.emplace_back();
      if (!next(kMiMatrix)) return false;
      return Matrix(e, depth + 1, &out->children.back());
    }
    if (!next(kMiInt32)) return false;
    for (size_t i = 0; i + 4 <= e.size(); i += 4) out->dims.push_back(U32(e.data() + i));
    if (!next(kMiInt8)) return false;
    out->name = std::string(e);
    if (out->cls == kMxCell) {
      const size_t n = out->elements();
      for (size_t i = 0; i < n; ++i) {
        out->children.emplace_back();
        if (!next(kMiMatrix) || !Matrix(e, depth + 1, &out->children.back())) return false;
      }
      return true;
    }
    if (out->cls == kMxStruct || out->cls == kMxObject) {
      if (out->cls == kMxObject && !next(kMiInt8)) return false;
      if (!next(kMiInt32) || e.size() < 4) return false;
      const size_t len = U32(e.data());
      if (!next(kMiInt8)) return false;
      if (len == 0 && !e.empty()) return Fail("struct field names without a length");
      for (size_t i = 0; len && i + len <= e.size(); i += len) {
        std::string f(e.substr(i, len));
        f.resize(std::strlen(f.c_str()));
        out->fields.push_back(f);
      }
      const size_t n = out->elements() * out->fields.size();
      for (size_t i = 0; i < n; ++i) {
        out->children.emplace_back();
        if (!next(kMiMatrix) || !Matrix(e, depth + 1, &out->children.back())) return false;
      }
      return true;
    }
    if (out->cls == kMxChar || (out->cls >= kMxDouble && out->cls <= kMxUint64)) {
      // The real part, then the imaginary part of a complex array: each must hold a value for
      // every element its dimensions claim (readers allocate from the claim).
      for (int part = 0; part < (out->complex ? 2 : 1); ++part) {
        if (!Next(d, &pos, &type, &owned, &e))
          return error_.empty() ? Fail("array without data") : false;
        if (TypeSize(type) == 0) return Fail("array data of an unknown type");
        if (e.size() / TypeSize(type) < out->elements())
          return Fail("array with fewer values than elements");
        if (part > 0) break;
        out->data_type = type;
        if (keep_data_)
          out->data = std::string(e.substr(0, e.size() / TypeSize(type) * TypeSize(type)));
      }
      return true;
    }
    if (out->cls == kMxSparse) {
      // Row indices, column starts (one per column and one more), then the values: each
      // element within the bytes it is given; the contents are not kept.
      if (!next(kMiInt32) || !next(kMiInt32)) return false;
      const size_t cols = out->dims.size() == 2 ? out->dims[1] : SIZE_MAX;
      if (cols == SIZE_MAX || e.size() / 4 < cols + 1)
        return Fail("sparse array with fewer column starts than columns");
      for (int part = 0; part < (out->complex ? 2 : 1) && pos < d.size(); ++part) {
        if (!Next(d, &pos, &type, &owned, &e))
          return error_.empty() ? Fail("sparse array without values") : false;
        if (TypeSize(type) == 0) return Fail("sparse array data of an unknown type");
      }
      return true;
    }
    return true;  // function handles ...: kept as a class without contents
  }

  bool Inflate(std::string_view in, std::string* out) {
    out->clear();
    z_stream z{};
    if (inflateInit(&z) != Z_OK) return Fail("zlib init failed");
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
    z.avail_in = static_cast<uInt>(in.size());
    int rc = Z_OK;
    std::string chunk(65536, '\0');  // on the heap: Inflate runs inside nested arrays
    while (rc == Z_OK) {
      z.next_out = reinterpret_cast<Bytef*>(&chunk[0]);
      z.avail_out = static_cast<uInt>(chunk.size());
      rc = inflate(&z, Z_NO_FLUSH);
      const size_t got = chunk.size() - z.avail_out;
      inflated_ += got;
      if (inflated_ > options_.max_inflated_bytes) {
        inflateEnd(&z);
        return Fail("inflates to more than the allowed size");
      }
      out->append(chunk.data(), got);
      if (rc == Z_BUF_ERROR && z.avail_in == 0) break;  // truncated: keep what came out
      if (rc == Z_OK && got == 0 && z.avail_in == 0) break;
    }
    inflateEnd(&z);
    if (rc != Z_STREAM_END && rc != Z_BUF_ERROR && rc != Z_OK)
      return Fail("corrupt compressed element");
    return true;
  }

  bool Fail(const std::string& what) {
    if (error_.empty()) error_ = what;
    return false;
  }

 private:
  const MatTableOptions& options_;
  std::string path_;
  std::string error_;
  size_t inflated_ = 0;
  bool keep_data_ = true;
};

// --- MCOS subsystem metadata ---------------------------------------------------------------

struct Prop {
  uint32_t name = 0, kind = 0, value = 0;
};

struct Mcos {
  std::vector<std::string> names;                          // names[i - 1] is name i
  std::vector<std::string> classes;                        // by class id; [0] unused
  std::vector<std::pair<uint32_t, uint32_t>> objects_seg;  // by object id: (seg2, seg4) entry
  std::vector<uint32_t> object_class;                      // by object id
  std::vector<std::vector<Prop>> seg2, seg4;               // property lists by entry
  const std::vector<Node>* cells = nullptr;                // the FileWrapper__ cell

  std::string Name(uint32_t i) const { return i >= 1 && i <= names.size() ? names[i - 1] : ""; }
  std::string ClassOf(uint32_t obj) const {
    if (obj >= object_class.size() || object_class[obj] >= classes.size()) return "";
    return classes[object_class[obj]];
  }
  // The value of property `prop` of object `obj`: a cell of the FileWrapper__, or nullptr.
  const Node* Property(uint32_t obj, const std::string& prop) const {
    if (obj >= objects_seg.size()) return nullptr;
    for (int seg = 0; seg < 2; ++seg) {
      const uint32_t entry = seg == 0 ? objects_seg[obj].first : objects_seg[obj].second;
      const auto& lists = seg == 0 ? seg2 : seg4;
      if (entry == 0 || entry >= lists.size()) continue;
      for (const Prop& p : lists[entry]) {
        if (Name(p.name) != prop || p.kind != 1) continue;
        const size_t cell = size_t{p.value} + kPropCellOffset;
        if (cell < cells->size()) return &(*cells)[cell];
      }
    }
    return nullptr;
  }
};

bool ParsePropLists(std::string_view seg, std::vector<std::vector<Prop>>* lists) {
  lists->emplace_back();  // entry 0: the 8 zero bytes every segment starts with
  size_t pos = 8;
  while (pos + 4 <= seg.size()) {
    const size_t n = U32(seg.data() + pos);
    pos += 4;
    if (n > (seg.size() - pos) / 12) return false;
    std::vector<Prop> props(n);
    for (Prop& p : props) {
      p = {U32(seg.data() + pos), U32(seg.data() + pos + 4), U32(seg.data() + pos + 8)};
      pos += 12;
    }
    lists->push_back(std::move(props));
    pos = (pos + 7) / 8 * 8;
  }
  return true;
}

bool ParseMcos(const Node& metadata, Mcos* m, std::string* why) {
  const std::string& b = metadata.data;
  if (metadata.data_type != kMiUint8 || b.size() < 40) {
    *why = "subsystem metadata missing";
    return false;
  }
  const uint32_t version = U32(b.data());
  if (version < 2 || version > 4) {
    *why = "MCOS metadata version " + std::to_string(version) + " not known";
    return false;
  }
  const uint32_t nstr = U32(b.data() + 4);
  uint32_t off[8];
  for (int i = 0; i < 8; ++i) off[i] = U32(b.data() + 8 + 4 * i);
  for (int i = 0; i < 5; ++i) {
    if (off[i] > off[i + 1] || off[i + 1] > b.size() || (i == 0 && off[0] < 40)) {
      *why = "MCOS metadata segments out of order";
      return false;
    }
  }
  size_t pos = 40;
  for (uint32_t i = 0; i < nstr && pos < off[0]; ++i) {
    size_t end = b.find('\0', pos);
    if (end == std::string::npos || end > off[0]) end = off[0];
    m->names.push_back(b.substr(pos, end - pos));
    pos = end + 1;
  }
  for (size_t p = off[0]; p + 16 <= off[1]; p += 16) {
    const std::string pkg = m->Name(U32(b.data() + p)), cls = m->Name(U32(b.data() + p + 4));
    m->classes.push_back(pkg.empty() ? cls : pkg + "." + cls);
  }
  for (size_t p = off[2]; p + 24 <= off[3]; p += 24) {
    m->object_class.push_back(U32(b.data() + p));
    m->objects_seg.emplace_back(U32(b.data() + p + 12), U32(b.data() + p + 16));
  }
  if (!ParsePropLists(std::string_view(b).substr(off[1], off[2] - off[1]), &m->seg2) ||
      !ParsePropLists(std::string_view(b).substr(off[3], off[4] - off[3]), &m->seg4)) {
    *why = "MCOS property lists malformed";
    return false;
  }
  return true;
}

// The object ids an MCOS reference array stands for, and its class id; false if `n` is not one.
bool ObjectRef(const Node& n, std::vector<uint32_t>* ids, uint32_t* class_id) {
  if (n.cls != 13 || n.count() < 4 || static_cast<uint32_t>(n.Number(0)) != kObjectRefMagic)
    return false;
  const size_t nd = static_cast<size_t>(n.Number(1));
  if (nd < 1 || 2 + nd >= n.count()) return false;
  size_t count = 1;
  for (size_t i = 0; i < nd; ++i) {
    count *= static_cast<size_t>(n.Number(2 + i));
    if (count > n.count()) return false;
  }
  if (2 + nd + count + 1 > n.count()) return false;
  ids->clear();
  for (size_t i = 0; i < count; ++i) ids->push_back(static_cast<uint32_t>(n.Number(2 + nd + i)));
  *class_id = static_cast<uint32_t>(n.Number(2 + nd + count));
  return true;
}

// A MATLAB `string` array's saved form: uint64 [version, ndims, dims..., lengths..., UTF-16
// code units packed four to a word].
bool StringArray(const Node& any, std::vector<std::string>* out) {
  if (any.cls != kMxUint64 || any.count() < 2) return false;
  const size_t words = any.count();
  const size_t nd = any.Word(1);
  if (nd < 1 || nd > 8 || 2 + nd > words) return false;
  size_t count = 1;
  for (size_t i = 0; i < nd; ++i) {
    const uint64_t d = any.Word(2 + i);
    if (d > words || (d && count > (words - 2 - nd) / d)) return false;
    count *= d;
  }
  if (count > words - 2 - nd) return false;
  const size_t chars_at = (2 + nd + count) * 8;
  const size_t nchars = any.data.size() > chars_at ? (any.data.size() - chars_at) / 2 : 0;
  size_t c = 0;
  out->clear();
  for (size_t i = 0; i < count; ++i) {
    uint64_t len = any.Word(2 + nd + i);
    std::string s;
    if (len <= nchars - c) {  // a missing string has an all-ones length: left empty
      for (uint64_t k = 0; k < len; ++k, ++c) {
        const auto* p = reinterpret_cast<const unsigned char*>(any.data.data() + chars_at + 2 * c);
        unsigned code = p[0] | p[1] << 8;
        s.push_back(code < 128 ? static_cast<char>(code) : '?');
      }
    }
    out->push_back(std::move(s));
  }
  return true;
}

// The texts of a string or categorical object; false for other classes.
bool ObjectTexts(const Mcos& m, uint32_t obj, std::vector<std::string>* out) {
  const std::string cls = m.ClassOf(obj);
  if (cls == "string") {
    const Node* any = m.Property(obj, "any");
    return any && StringArray(*any, out);
  }
  if (cls == "categorical") {
    const Node* names = m.Property(obj, "categoryNames");
    const Node* codes = m.Property(obj, "codes");
    if (!names || !codes || names->cls != kMxCell || !codes->data_type) return false;
    out->clear();
    for (size_t i = 0; i < std::min(codes->elements(), codes->count()); ++i) {
      const double k = codes->Number(i);  // 1-based; 0 is <undefined>
      const bool ok = k >= 1 && k <= names->children.size() &&
                      names->children[static_cast<size_t>(k) - 1].cls == kMxChar;
      out->push_back(ok ? names->children[static_cast<size_t>(k) - 1].Text() : "");
    }
    return true;
  }
  return false;
}

// Row r of an R x L char matrix (column-major), trailing blanks removed.
std::string CharRow(const Node& n, size_t r) {
  const size_t rows = n.dims[0], cols = n.dims.size() > 1 ? n.dims[1] : 1;
  std::string s;
  for (size_t c = 0; c < cols; ++c) {
    double code = n.Number(r + c * rows);
    s.push_back(code >= 0 && code < 128 ? static_cast<char>(code) : '?');
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

// Appends the columns of variable `name` (`rows` rows); false (with why) if its kind is not read.
bool AddColumns(const Mcos& m, const std::string& name, const Node& v, size_t rows,
                std::vector<MatTableColumn>* cols, std::string* why) {
  std::vector<uint32_t> ids;
  uint32_t class_id = 0;
  if (ObjectRef(v, &ids, &class_id)) {
    if (ids.size() != 1) {
      *why = "an array of objects";
      return false;
    }
    std::vector<std::string> texts;
    if (!ObjectTexts(m, ids[0], &texts)) {
      *why = "class '" + m.ClassOf(ids[0]) + "' not read";
      return false;
    }
    if (texts.size() != rows) {
      *why = std::to_string(texts.size()) + " values for " + std::to_string(rows) + " rows";
      return false;
    }
    cols->push_back({name, {}, std::move(texts)});
    return true;
  }
  const size_t r = v.dims.empty() ? 0 : v.dims[0];
  const size_t c = v.dims.size() > 1 ? v.dims[1] : 1;
  if (v.dims.size() > 2) {
    *why = "more than two dimensions";
    return false;
  }
  if (v.data_type && v.elements() > v.count()) {
    *why = "fewer values than elements";
    return false;
  }
  if (v.cls >= kMxDouble && v.cls <= kMxUint64) {
    if (r != rows && !(r == 1 && c == rows)) {
      *why = "size " + std::to_string(r) + "x" + std::to_string(c);
      return false;
    }
    const size_t k = r == rows ? c : 1;
    for (size_t j = 0; j < k; ++j) {
      MatTableColumn col{
          k == 1 ? name : name + "[" + std::to_string(j) + "]", std::vector<double>(rows), {}};
      for (size_t i = 0; i < rows; ++i) col.numbers[i] = v.Number(i + j * rows);
      cols->push_back(std::move(col));
    }
    return true;
  }
  if (v.cls == kMxChar && r == rows) {
    MatTableColumn col{name, {}, std::vector<std::string>(rows)};
    for (size_t i = 0; i < rows; ++i) col.texts[i] = CharRow(v, i);
    cols->push_back(std::move(col));
    return true;
  }
  if (v.cls == kMxCell && v.children.size() == rows) {
    MatTableColumn col{name, {}, std::vector<std::string>(rows)};
    for (size_t i = 0; i < rows; ++i) {
      const Node& e = v.children[i];
      if (e.cls == kMxChar) col.texts[i] = e.Text();
    }
    cols->push_back(std::move(col));
    return true;
  }
  *why =
      "class " + std::to_string(v.cls) + " of size " + std::to_string(r) + "x" + std::to_string(c);
  return false;
}

// --- Names and time axis ---------------------------------------------------------------------

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// MATLAB's ROS tools flatten message fields by plain concatenation ("Header"+"stamp"+"secs");
// the sensor_msgs field names are put back between dots so that FieldPicker finds the roles.
std::string SplitRosName(const std::string& name) {
  static const std::vector<std::string> kWords = {"linear_acceleration_covariance",
                                                  "angular_velocity_covariance",
                                                  "magnetic_field_covariance",
                                                  "orientation_covariance",
                                                  "position_covariance",
                                                  "linear_acceleration",
                                                  "angular_velocity",
                                                  "magnetic_field",
                                                  "orientation",
                                                  "frame_id",
                                                  "nsecs",
                                                  "secs",
                                                  "nanosec",
                                                  "stamp",
                                                  "seq",
                                                  "header"};
  static const std::vector<std::string> kVectors = {"linear_acceleration", "angular_velocity",
                                                    "magnetic_field", "orientation"};
  std::string rest = name, out;
  auto peel = [&](const std::string& w) {
    const std::string low = Lower(rest);
    if (low.size() < w.size() || low.compare(low.size() - w.size(), w.size(), w) != 0) return false;
    out = "." + rest.substr(rest.size() - w.size()) + out;
    rest.erase(rest.size() - w.size());
    return true;
  };
  bool peeled = true;
  while (peeled && !rest.empty()) {
    peeled = false;
    // A single axis letter only right after a vector field ("angular_velocityx").
    if (out.empty() && rest.size() > 1 && std::strchr("xyzwXYZW", rest.back())) {
      const std::string low = Lower(rest.substr(0, rest.size() - 1));
      for (const std::string& v : kVectors) {
        if (low.size() >= v.size() && low.compare(low.size() - v.size(), v.size(), v) == 0) {
          out = "." + rest.substr(rest.size() - 1);
          rest.pop_back();
          peeled = true;
          break;
        }
      }
      if (peeled) continue;
    }
    for (const std::string& w : kWords) {
      if (peel(w)) {
        peeled = true;
        break;
      }
    }
  }
  if (out.empty()) return name;
  return rest.empty() ? out.substr(1) : rest + out;
}

int64_t CivilDays(int y, unsigned m, unsigned d) {  // days since 1970-01-01 (proleptic)
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<int64_t>(doe) - 719468;
}

// "2022/10/24/20:54:15.039913", "2022-10-24 20:54:15", "2022-10-24T20:54:15.5" as seconds since
// 1970 of that wall-clock time (zone not applied); NaN otherwise.
double WallClockSeconds(const std::string& s) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, used = 0;
  char s1 = 0, s2 = 0, s3 = 0;
  if (std::sscanf(s.c_str(), "%4d%c%2d%c%2d%c%2d:%2d:%n", &y, &s1, &mo, &s2, &d, &s3, &h, &mi,
                  &used) != 8 ||
      used == 0)
    return std::nan("");
  if ((s1 != '/' && s1 != '-') || s2 != s1 || (s3 != '/' && s3 != ' ' && s3 != 'T'))
    return std::nan("");
  char* end = nullptr;
  const double sec = std::strtod(s.c_str() + used, &end);
  if (end == s.c_str() + used || !(sec >= 0 && sec < 61)) return std::nan("");
  if (y < 1970 || y > 2200 || mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59)
    return std::nan("");
  return static_cast<double>(CivilDays(y, mo, d)) * kSecondsPerDay + h * 3600.0 + mi * 60.0 + sec;
}

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::string ZoneText(double offset_s) {
  const int minutes = static_cast<int>(std::lround(std::fabs(offset_s) / 60));
  char buf[32];
  std::snprintf(buf, sizeof buf, "UTC%c%02d:%02d", offset_s < 0 ? '-' : '+', minutes / 60,
                minutes % 60);
  return buf;
}

// Turns date-time text columns into Unix seconds. The zone comes from header stamps in the same
// table: Unix seconds, or UTC seconds of day; in the latter case the stamp is also given as a
// "utc_time" text column (the fix time for the GGA written from the row).
void PrepareTimeAxis(const MatTableOptions& options, MatTable* t) {
  int sec_col = -1, nsec_col = -1, clock_col = -1;
  std::vector<double> wall;
  for (size_t i = 0; i < t->columns.size(); ++i) {
    const MatTableColumn& c = t->columns[i];
    std::string flat;
    for (char ch : Lower(c.name))
      if (std::isalnum(static_cast<unsigned char>(ch))) flat += ch;
    auto ends = [&](const std::string& w) {
      return flat.size() >= w.size() && flat.compare(flat.size() - w.size(), w.size(), w) == 0;
    };
    if (!c.numbers.empty() && sec_col < 0 && (ends("headerstampsecs") || ends("headerstampsec")))
      sec_col = static_cast<int>(i);
    if (!c.numbers.empty() && nsec_col < 0 &&
        (ends("headerstampnsecs") || ends("headerstampnanosec")))
      nsec_col = static_cast<int>(i);
    if (!c.texts.empty() && clock_col < 0 && !c.texts.empty() &&
        std::isfinite(WallClockSeconds(c.texts.front()))) {
      clock_col = static_cast<int>(i);
      for (const std::string& s : c.texts) wall.push_back(WallClockSeconds(s));
    }
  }
  if (clock_col < 0) return;
  MatTableColumn& clock = t->columns[clock_col];
  std::vector<double> stamp(t->rows, std::nan(""));
  bool unix_stamps = false, day_stamps = false;
  if (sec_col >= 0) {
    size_t in_day = 0, in_unix = 0;
    for (size_t i = 0; i < t->rows; ++i) {
      const double s = t->columns[sec_col].numbers[i];
      const double ns = nsec_col >= 0 ? t->columns[nsec_col].numbers[i] : 0;
      if (!std::isfinite(s)) continue;
      stamp[i] = s + (std::isfinite(ns) && std::fabs(ns) < 1e10 ? ns * 1e-9 : 0);
      in_day += s >= 0 && s < kSecondsPerDay;
      in_unix += s >= 3e8 && s <= 5e9;
    }
    unix_stamps = in_unix > 0 && in_unix == t->rows;
    day_stamps = !unix_stamps && in_day > 0 && in_day == t->rows;
  }
  const std::string what = "column '" + clock.name + "' (wall-clock text)";
  const std::string where = t->var + ": " + what;
  double zone = 0;
  std::vector<double> lag(t->rows, std::nan(""));
  if (unix_stamps) {
    std::vector<double> d(t->rows);
    for (size_t i = 0; i < t->rows; ++i) d[i] = wall[i] - stamp[i];
    const double m = Median(d);
    zone = std::round(m / kZoneStepS) * kZoneStepS;
    if (!(std::fabs(m - zone) < kMaxStampSpreadS)) {
      t->notes.push_back(where + " does not follow the header stamps; left as text");
      return;
    }
    t->notes.push_back(where + " is local time " + ZoneText(zone) +
                       " (found against the Unix header stamps); converted to Unix time");
  } else if (day_stamps) {
    std::vector<double> d(t->rows);
    for (size_t i = 0; i < t->rows; ++i)
      d[i] =
          std::fmod(std::fmod(wall[i] - stamp[i], kSecondsPerDay) + kSecondsPerDay, kSecondsPerDay);
    const double m = Median(d);
    zone = std::round(m / kZoneStepS) * kZoneStepS;
    if (zone > 14 * 3600.0) zone -= kSecondsPerDay;
    double m_wrapped = m > 14 * 3600.0 + kZoneStepS ? m - kSecondsPerDay : m;
    const double median_lag = m_wrapped - zone;
    if (!(std::fabs(median_lag) <= options.max_stamp_lag_s)) {
      t->notes.push_back(where + " and the UTC-of-day header stamps differ by " +
                         Printf("%.0f", m) + " s, not a time zone; left as text");
      return;
    }
    MatTableColumn utc{"utc_time", {}, std::vector<std::string>(t->rows)};
    double lo = 1e9, hi = -1e9;
    for (size_t i = 0; i < t->rows; ++i) {
      const double s = stamp[i];
      if (!std::isfinite(s)) continue;
      lo = std::min(lo, s), hi = std::max(hi, s);
      const int h = static_cast<int>(s / 3600), mi = static_cast<int>(std::fmod(s, 3600) / 60);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%02d:%02d:%06.3f", h, mi, std::fmod(s, 60.0));
      utc.texts[i] = buf;
    }
    t->notes.push_back(
        t->var + ": header stamps '" + t->columns[sec_col].name + "' are UTC seconds of day (" +
        Printf("%.0f", lo) + ".." + Printf("%.0f", hi) +
        "), not Unix time: receive times taken from " + what + ", local time " + ZoneText(zone) +
        " found against those stamps; the stamps are kept as " + "the fix times (UTC of day), " +
        Printf("%.2f", median_lag) + " s (median) before the receive time");
    t->columns.push_back(std::move(utc));
  } else {
    t->notes.push_back(where + " has no header stamps to find its time zone from; taken as UTC");
  }
  MatTableColumn& c = t->columns[clock_col];  // columns may have grown: look it up again
  c.numbers.assign(t->rows, std::nan(""));
  for (size_t i = 0; i < t->rows; ++i) c.numbers[i] = wall[i] - zone;
  c.texts.clear();
}

Status Fail(const std::string& path, const std::string& what) {
  return Status::Error(path + ": MATLAB table object: " + what);
}

}  // namespace

Status ParseMatTables(std::string_view bytes, const std::string& path,
                      const MatTableOptions& options, std::vector<MatTable>* tables) {
  tables->clear();
  if (bytes.size() < 128) return Status::Error(path + ": too short for a MAT v5 file");
  if (bytes[126] != 'I' || bytes[127] != 'M')
    return Fail(path, "big-endian MAT files are not read");
  const uint64_t subsys = U64(bytes.data() + 116);
  Parser parser(options, path);
  struct Ref {
    std::string var;
    Node node;
  };
  std::vector<Ref> refs;
  Node workspace;
  bool have_workspace = false;
  size_t pos = 128;
  while (pos < bytes.size()) {
    const size_t at = pos;
    uint32_t type = 0;
    std::string owned;
    std::string_view data;
    if (!parser.Next(bytes, &pos, &type, &owned, &data)) break;
    if (type != kMiMatrix) continue;
    Node n;
    if (!parser.Matrix(data, 0, &n)) return Fail(path, parser.error());
    if (n.cls == kMxOpaque && n.type_system == "MCOS" &&
        (n.class_name == "table" || n.class_name == "timetable") && !n.children.empty()) {
      refs.push_back({n.name, std::move(n.children.front())});
    } else if ((at == subsys || n.name == "__function_workspace__" || n.name.empty()) &&
               n.cls == 9 && n.data_type == kMiUint8) {
      workspace = std::move(n);
      have_workspace = true;
    }
  }
  if (!parser.error().empty() && refs.empty()) return Fail(path, parser.error());
  if (refs.empty()) return Status::Ok();
  if (!have_workspace) return Fail(path, "the file has no subsystem data (__function_workspace__)");

  // The subsystem data: a MAT stream without the 116-byte text, then one struct whose field
  // "MCOS" is the FileWrapper__ object.
  std::string_view ws(workspace.data);
  if (ws.size() < 16 || ws[2] != 'I' || ws[3] != 'M')
    return Fail(path, "subsystem data does not start like a MAT stream");
  size_t wpos = 8;
  uint32_t type = 0;
  std::string owned;
  std::string_view data;
  Node top;
  if (!parser.Next(ws, &wpos, &type, &owned, &data) || type != kMiMatrix ||
      !parser.Matrix(data, 0, &top))
    return Fail(path, "subsystem data unreadable: " + parser.error());
  const Node* wrapper = top.Field("MCOS");
  if (!wrapper || wrapper->cls != kMxOpaque || wrapper->class_name != "FileWrapper__" ||
      wrapper->children.empty() || wrapper->children[0].cls != kMxCell ||
      wrapper->children[0].children.size() < 3)
    return Fail(path, "subsystem data holds no MCOS FileWrapper__ cell");
  const std::vector<Node>& cells = wrapper->children[0].children;
  Mcos mcos;
  mcos.cells = &cells;
  std::string why;
  if (!ParseMcos(cells[0], &mcos, &why)) return Fail(path, why);

  for (const Ref& r : refs) {
    std::vector<uint32_t> ids;
    uint32_t class_id = 0;
    if (!ObjectRef(r.node, &ids, &class_id) || ids.size() != 1)
      return Fail(path, "'" + r.var + "' is not a single object reference");
    const uint32_t obj = ids[0];
    if (mcos.ClassOf(obj) != "table")
      return Fail(path, "'" + r.var + "' is of class '" + mcos.ClassOf(obj) + "', not table");
    const Node* data_prop = mcos.Property(obj, "data");
    const Node* names = mcos.Property(obj, "varnames");
    const Node* nrows = mcos.Property(obj, "nrows");
    if (!data_prop || !names || data_prop->cls != kMxCell || names->cls != kMxCell ||
        data_prop->children.size() != names->children.size())
      return Fail(path, "'" + r.var + "' has no data cell matching its variable names");
    MatTable t;
    t.var = r.var;
    if (nrows && nrows->data_type && nrows->count() == 1 && nrows->Number(0) >= 0) {
      t.rows = static_cast<size_t>(nrows->Number(0));
    } else if (!data_prop->children.empty() && !data_prop->children[0].dims.empty()) {
      t.rows = data_prop->children[0].dims[0];
    }
    std::vector<std::string> skipped;
    for (size_t i = 0; i < names->children.size(); ++i) {
      const std::string stored = names->children[i].Text();
      const std::string name = SplitRosName(stored);
      if (!AddColumns(mcos, name, data_prop->children[i], t.rows, &t.columns, &why))
        skipped.push_back("'" + stored + "' (" + why + ")");
    }
    std::string list;
    for (const std::string& s : skipped) list += (list.empty() ? "" : ", ") + s;
    t.notes.push_back(t.var + ": MATLAB table of " + std::to_string(t.rows) + " rows and " +
                      std::to_string(names->children.size()) + " variables read from the MCOS " +
                      "subsystem data" + (list.empty() ? "" : "; not read: " + list));
    PrepareTimeAxis(options, &t);
    tables->push_back(std::move(t));
  }
  return Status::Ok();
}

MatV5Check CheckMatV5(std::string_view bytes, const MatTableOptions& options) {
  MatV5Check check;
  if (bytes.size() < 128) {
    check.problem = "too short for a MAT v5 file";
    return check;
  }
  Parser parser(options, "", /*keep_data=*/false);
  size_t pos = 128;
  check.good_bytes = pos;
  while (pos < bytes.size()) {
    const size_t at = pos;
    uint32_t type = 0;
    std::string owned;
    std::string_view data;
    Node n;
    bool sound = parser.Next(bytes, &pos, &type, &owned, &data);
    if (sound && type == kMiMatrix) sound = parser.Matrix(data, 0, &n);
    if (!sound) {
      check.damaged_at = at;
      check.problem = "data element " + std::to_string(check.good_elements + 1) + " at byte " +
                      std::to_string(at) + (n.name.empty() ? "" : " (variable '" + n.name + "')") +
                      ": " + (parser.error().empty() ? "cut short" : parser.error());
      return check;
    }
    ++check.good_elements;
    check.good_bytes = pos;
  }
  return check;
}

Status ReadMatTables(const std::string& path, const MatTableOptions& options,
                     std::vector<MatTable>* tables) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ParseMatTables(bytes, path, options, tables);
}

}  // namespace navfuse
