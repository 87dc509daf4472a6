// MATLAB v5 .mat files (through libmatio): structs of arrays ("imu.timestamps",
// "imu.angular_velocity_x", ...) become named columns for FieldPicker, with the struct's name as
// the context hint; bare numeric matrices are recognised by shape and value ranges (the 13
// $VNYMR fields behind a Unix time; time, latitude, longitude, ... for GPS). MATLAB table objects
// (opaque MCOS classes) are read by drivers/mat_table and go through the same FieldPicker;
// other opaque classes, and tables whose columns are not usable, are declined with advice.
//
// Also here: CheckGpsHandedness, which settles a longitude whose sign a bare matrix lost by
// comparing the GPS track's turns with the gyro's.
#include <matio.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string_view>

#include "drivers/mat_table.h"
#include "drivers/readers.h"
#include "drivers/sentences.h"

namespace navfuse {
namespace {

// Unix time bounds used to recognise a time column (1979 .. 2128), in seconds.
constexpr double kUnixMinS = 3e8;
constexpr double kUnixMaxS = 5e9;
// Nested structs are flattened to "a.b.c" up to this depth.
constexpr int kMaxStructDepth = 4;
// Bytes of an opaque variable's start inflated to find its class name.
constexpr size_t kOpaqueProbeBytes = 4096;

struct MatVarDeleter {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatVarPtr = std::unique_ptr<matvar_t, MatVarDeleter>;

// One named column of a table built from a .mat variable.
struct MatColumn {
  std::string name;
  std::vector<double> numbers;     // row count entries, or empty if text
  std::vector<std::string> texts;  // row count entries, or empty if numeric
};

bool IsNumericClass(matio_classes c) {
  switch (c) {
    case MAT_C_DOUBLE:
    case MAT_C_SINGLE:
    case MAT_C_INT8:
    case MAT_C_UINT8:
    case MAT_C_INT16:
    case MAT_C_UINT16:
    case MAT_C_INT32:
    case MAT_C_UINT32:
    case MAT_C_INT64:
    case MAT_C_UINT64:
      return true;
    default:
      return false;
  }
}

size_t NumElements(const matvar_t* v) {
  if (v->rank <= 0 || v->dims == nullptr) return 0;
  size_t n = 1;
  for (int i = 0; i < v->rank; ++i) n *= v->dims[i];
  return n;
}

// Element i (column-major) of a real numeric variable as double.
double NumberAt(const matvar_t* v, size_t i) {
  const void* d = v->data;
  switch (v->class_type) {
    case MAT_C_DOUBLE:
      return static_cast<const double*>(d)[i];
    case MAT_C_SINGLE:
      return static_cast<const float*>(d)[i];
    case MAT_C_INT8:
      return static_cast<const int8_t*>(d)[i];
    case MAT_C_UINT8:
      return static_cast<const uint8_t*>(d)[i];
    case MAT_C_INT16:
      return static_cast<const int16_t*>(d)[i];
    case MAT_C_UINT16:
      return static_cast<const uint16_t*>(d)[i];
    case MAT_C_INT32:
      return static_cast<const int32_t*>(d)[i];
    case MAT_C_UINT32:
      return static_cast<const uint32_t*>(d)[i];
    case MAT_C_INT64:
      return static_cast<double>(static_cast<const int64_t*>(d)[i]);
    case MAT_C_UINT64:
      return static_cast<double>(static_cast<const uint64_t*>(d)[i]);
    default:
      return kNaN;
  }
}

bool Readable(const matvar_t* v) {
  return v != nullptr && v->data != nullptr && !v->isComplex && v->rank == 2 &&
         IsNumericClass(v->class_type);
}

// Character i of a char array (8- or 16-bit storage); non-ASCII becomes '?'.
char CharAt(const matvar_t* v, size_t i) {
  unsigned code = v->data_size == 2 ? static_cast<const uint16_t*>(v->data)[i]
                                    : static_cast<const uint8_t*>(v->data)[i];
  return code < 128 ? static_cast<char>(code) : '?';
}

// Row r of an R x L char matrix, trailing blanks and NULs removed.
std::string CharRow(const matvar_t* v, size_t r) {
  const size_t rows = v->dims[0], cols = v->dims[1];
  std::string s;
  for (size_t c = 0; c < cols; ++c) s.push_back(CharAt(v, r + c * rows));
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

std::string DimsText(const matvar_t* v) {
  std::string s;
  for (int i = 0; i < v->rank; ++i) {
    if (i) s += "x";
    s += std::to_string(v->dims[i]);
  }
  return s;
}

const char* ClassText(matio_classes c) {
  switch (c) {
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_CELL:
      return "cell";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_OBJECT:
      return "object";
    case MAT_C_FUNCTION:
      return "function";
    case MAT_C_OPAQUE:
      return "opaque object";
    case MAT_C_EMPTY:
      return "empty";
    default:
      return IsNumericClass(c) ? "numeric" : "unknown";
  }
}

// The row count of a struct of arrays: the length of its time vector if it has one, else the
// most common vector length.
size_t StructRowCount(matvar_t* s) {
  const unsigned nf = Mat_VarGetNumberOfFields(s);
  char* const* names = Mat_VarGetStructFieldnames(s);
  std::vector<size_t> lengths;
  for (unsigned i = 0; i < nf; ++i) {
    matvar_t* f = Mat_VarGetStructFieldByIndex(s, i, 0);
    if (!Readable(f)) continue;
    size_t len = std::max(f->dims[0], f->dims[1]);
    if (std::min(f->dims[0], f->dims[1]) != 1 || len < 2) continue;
    std::string name = names && names[i] ? names[i] : "";
    std::transform(name.begin(), name.end(), name.begin(), ::tolower);
    if (name.find("time") != std::string::npos || name == "t") return len;
    lengths.push_back(len);
  }
  if (lengths.empty()) return 0;
  std::sort(lengths.begin(), lengths.end());
  size_t best = lengths[0], best_count = 0;
  for (size_t i = 0; i < lengths.size();) {
    size_t j = i;
    while (j < lengths.size() && lengths[j] == lengths[i]) ++j;
    if (j - i > best_count) {
      best = lengths[i];
      best_count = j - i;
    }
    i = j;
  }
  return best;
}

// Appends the columns of one struct field with `rows` rows: an N-vector, an N x k matrix
// (name[i]), a char matrix of N strings, a cell of N strings, a scalar (repeated), or a nested
// struct (name.field). Fields of other shapes are skipped.
void AddFieldColumns(const std::string& name, matvar_t* f, size_t rows, int depth,
                     std::vector<MatColumn>* cols) {
  if (f == nullptr || f->rank != 2) return;
  const size_t r = f->dims[0], c = f->dims[1];
  if (Readable(f)) {
    const size_t n = r * c;
    if (n == rows || n == 1) {
      MatColumn col{name, std::vector<double>(rows), {}};
      for (size_t i = 0; i < rows; ++i) col.numbers[i] = NumberAt(f, n == 1 ? 0 : i);
      cols->push_back(std::move(col));
    } else if (r == rows || c == rows) {
      const size_t k = r == rows ? c : r;
      for (size_t j = 0; j < k; ++j) {
        MatColumn col{name + "[" + std::to_string(j) + "]", std::vector<double>(rows), {}};
        for (size_t i = 0; i < rows; ++i)
          col.numbers[i] = NumberAt(f, r == rows ? i + j * r : j + i * r);
        cols->push_back(std::move(col));
      }
    }
    return;
  }
  if (f->class_type == MAT_C_CHAR && f->data != nullptr) {
    MatColumn col{name, {}, std::vector<std::string>(rows)};
    if (r == rows) {
      for (size_t i = 0; i < rows; ++i) col.texts[i] = CharRow(f, i);
    } else if (r == 1 && c == rows) {
      for (size_t i = 0; i < rows; ++i) col.texts[i] = std::string(1, CharAt(f, i));
    } else if (r == 1) {
      std::string s = CharRow(f, 0);
      std::fill(col.texts.begin(), col.texts.end(), s);
    } else {
      return;
    }
    cols->push_back(std::move(col));
    return;
  }
  if (f->class_type == MAT_C_CELL && r * c == rows) {
    MatColumn col{name, {}, std::vector<std::string>(rows)};
    bool any = false;
    for (size_t i = 0; i < rows; ++i) {
      matvar_t* e = Mat_VarGetCell(f, static_cast<int>(i));
      if (e && e->class_type == MAT_C_CHAR && e->data && e->rank == 2 && e->dims[0] >= 1) {
        col.texts[i] = CharRow(e, 0);
        any = true;
      }
    }
    if (any) cols->push_back(std::move(col));
    return;
  }
  if (f->class_type == MAT_C_STRUCT && r * c == 1 && depth < kMaxStructDepth) {
    const unsigned nf = Mat_VarGetNumberOfFields(f);
    char* const* names = Mat_VarGetStructFieldnames(f);
    for (unsigned i = 0; i < nf; ++i) {
      std::string sub = names && names[i] ? names[i] : "field" + std::to_string(i);
      AddFieldColumns(name + "." + sub, Mat_VarGetStructFieldByIndex(f, i, 0), rows, depth + 1,
                      cols);
    }
  }
}

// Hands a table of columns to FieldPicker row by row. False if the picker finds nothing.
bool AddTable(const std::string& path, const std::string& var, const std::vector<MatColumn>& cols,
              size_t rows, const ColumnMap* map, DriveBuilder* out, std::string* described) {
  std::vector<std::string> names;
  for (const MatColumn& c : cols) names.push_back(c.name);
  FieldPicker picker(names, var, map);
  if (picker.kind() == FieldPicker::Kind::kNothing) return false;
  *described = picker.Describe();
  std::vector<FieldValue> values(cols.size());
  const std::string file = path + " " + var;
  for (size_t i = 0; i < rows; ++i) {
    for (size_t j = 0; j < cols.size(); ++j) {
      FieldValue& v = values[j];
      if (!cols[j].numbers.empty()) {
        v.number = cols[j].numbers[i];
        v.is_text = false;
        v.text.clear();
      } else {
        v.number = kNaN;
        v.is_text = true;
        v.text = cols[j].texts[i];
      }
    }
    picker.Add(values, 0, SourceRef{file, static_cast<int64_t>(i + 1)}, out);
  }
  return true;
}

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Seconds per unit of a Unix time column, judged from its median: s, ms, us or ns; 0 if it is
// not Unix time.
double UnixTimeScale(const std::vector<double>& t) {
  const double m = Median(t);
  for (double scale : {1.0, 1e-3, 1e-6, 1e-9}) {
    if (m * scale >= kUnixMinS && m * scale <= kUnixMaxS) return scale;
  }
  return 0;
}

bool AllWithin(const std::vector<double>& v, double lo, double hi) {
  size_t finite = 0;
  for (double x : v) {
    if (!std::isfinite(x)) continue;
    if (x < lo || x > hi) return false;
    ++finite;
  }
  return finite > 0;
}

struct BareMatrixResult {
  bool recognised = false;
  std::string what;
};

// A numeric matrix without names: the VN-100 $VNYMR layout (time + 12 fields) or a GPS layout
// (time, latitude, longitude[, altitude, ...]). Rows are samples (a transposed matrix, fields
// in rows, is accepted).
BareMatrixResult AddBareMatrix(const std::string& path, const std::string& var, matvar_t* v,
                               DriveBuilder* out) {
  BareMatrixResult result;
  if (!Readable(v)) return result;
  size_t rows = v->dims[0], width = v->dims[1];
  bool transposed = false;
  auto looks_like = [](size_t w) { return w == 13 || (w >= 3 && w <= 8); };
  // Samples outnumber fields: the longer side is the sample axis.
  if (looks_like(rows) && width > rows) {
    std::swap(rows, width);
    transposed = true;
  }
  if (rows < 2 || !looks_like(width)) return result;
  auto column = [&](size_t j) {
    std::vector<double> c(rows);
    for (size_t i = 0; i < rows; ++i) {
      c[i] = NumberAt(v, transposed ? j + i * v->dims[0] : i + j * v->dims[0]);
    }
    return c;
  };
  std::vector<double> t = column(0);
  const double scale = UnixTimeScale(t);
  if (scale == 0) return result;
  for (double& x : t) x *= scale;

  std::vector<MatColumn> cols;
  ColumnMap map;
  cols.push_back({"time_s", t, {}});
  map.role_to_column["t"] = "time_s";
  std::string kind;
  if (width == 13) {
    // $VNYMR field order; accept only if the specific force looks like gravity at rest.
    std::vector<double> ax = column(7), ay = column(8), az = column(9), norm(rows);
    for (size_t i = 0; i < rows; ++i)
      norm[i] = std::sqrt(ax[i] * ax[i] + ay[i] * ay[i] + az[i] * az[i]);
    const double g = Median(norm);
    if (!(g > 5 && g < 15)) return result;
    static const char* kRoles[] = {"yaw",     "pitch",   "roll",    "mag_x",  "mag_y",  "mag_z",
                                   "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"};
    for (size_t j = 1; j < 13; ++j) {
      cols.push_back({kRoles[j - 1], column(j), {}});
      map.role_to_column[kRoles[j - 1]] = kRoles[j - 1];
    }
    kind = "VN-100 $VNYMR fields";
  } else {
    std::vector<double> lat = column(1), lon = column(2);
    if (!AllWithin(lat, -90, 90) || !AllWithin(lon, -180, 180)) return result;
    cols.push_back({"lat", lat, {}});
    cols.push_back({"lon", lon, {}});
    map.role_to_column["lat"] = "lat";
    map.role_to_column["lon"] = "lon";
    if (width >= 4) {
      cols.push_back({"alt", column(3), {}});
      map.role_to_column["alt"] = "alt";
    }
    for (size_t j = 4; j < width; ++j)
      cols.push_back({"col" + std::to_string(j + 1), column(j), {}});
    kind = "GPS time, latitude, longitude";
    // A bare matrix has no hemisphere letters: a positive longitude may be a west longitude
    // whose sign was dropped. CheckGpsHandedness settles it against the gyro.
    if (Median(lon) > 0) {
      out->Note(std::string(kLongitudeSignUnverified) + ": " + path + " " + var +
                " holds positive (east) longitudes without hemisphere letters; read with its IMU "
                "recording they are checked against the gyro's turns");
    }
  }
  std::string described;
  if (!AddTable(path, var, cols, rows, &map, out, &described)) return result;
  result.recognised = true;
  const char* unit = scale == 1 ? "s" : scale == 1e-3 ? "ms" : scale == 1e-6 ? "us" : "ns";
  result.what = var + ": " + std::to_string(rows) + "x" + std::to_string(width) +
                " matrix read as " + kind + " (time in Unix " + unit + ")";
  return result;
}

// --- MATLAB objects (MCOS): matio shows them as opaque variables without their class name. ---

uint32_t U32(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// Reads a little-endian MAT v5 data element at *p (small or normal form) of type miINT8/miUINT8.
bool ReadTextElement(const unsigned char*& p, const unsigned char* end, std::string* s) {
  if (end - p < 8) return false;
  uint32_t tag = U32(p);
  if (tag >> 16) {  // small element: 2 bytes type, 2 bytes size, 4 bytes data
    uint32_t n = tag >> 16;
    if (n > 4) return false;
    s->assign(reinterpret_cast<const char*>(p + 4), n);
    p += 8;
    return true;
  }
  uint32_t n = U32(p + 4);
  if (static_cast<size_t>(end - p - 8) < n) return false;
  s->assign(reinterpret_cast<const char*>(p + 8), n);
  p += 8 + ((n + 7) / 8) * 8;
  return true;
}

struct OpaqueVar {
  std::string name;
  std::string type_system;  // "MCOS"
  std::string class_name;   // "table", "timetable", "string", ...
};

// The opaque (class 17) variables at the top level of a little-endian MAT v5 file, with their
// class names, found by inflating the start of each compressed element.
std::vector<OpaqueVar> FindOpaqueVars(std::string_view data) {
  std::vector<OpaqueVar> found;
  if (data.size() < 136 || data[126] != 'I' || data[127] != 'M') return found;
  const unsigned char* base = reinterpret_cast<const unsigned char*>(data.data());
  size_t pos = 128;
  while (pos + 8 <= data.size()) {
    uint32_t type = U32(base + pos), n = U32(base + pos + 4);
    if (n > data.size() - pos - 8) break;
    std::vector<unsigned char> head;
    if (type == 15) {  // miCOMPRESSED
      head.resize(kOpaqueProbeBytes);
      z_stream z{};
      if (inflateInit(&z) == Z_OK) {
        z.next_in = const_cast<unsigned char*>(base + pos + 8);
        z.avail_in = n;
        z.next_out = head.data();
        z.avail_out = static_cast<uInt>(head.size());
        inflate(&z, Z_SYNC_FLUSH);
        head.resize(head.size() - z.avail_out);
        inflateEnd(&z);
      } else {
        head.clear();
      }
    } else if (type == 14) {  // miMATRIX
      head.assign(base + pos, base + pos + 8 + std::min<size_t>(n, kOpaqueProbeBytes));
    }
    // miMATRIX tag, array flags (class in the low byte), then name, type system, class name.
    if (head.size() >= 24 && U32(head.data()) == 14 && U32(head.data() + 8) == 6 &&
        (U32(head.data() + 16) & 0xFF) == MAT_C_OPAQUE) {
      const unsigned char* p = head.data() + 24;
      const unsigned char* end = head.data() + head.size();
      OpaqueVar v;
      if (ReadTextElement(p, end, &v.name) && ReadTextElement(p, end, &v.type_system) &&
          ReadTextElement(p, end, &v.class_name)) {
        found.push_back(v);
      } else {
        found.push_back({"?", "?", "?"});
      }
    }
    // Compressed elements are not padded to 8 bytes; the others are.
    pos += 8 + (type == 15 ? n : ((static_cast<size_t>(n) + 7) / 8) * 8);
  }
  return found;
}

// --- What libmatio is given ---------------------------------------------------------------
// libmatio allocates the size a variable's
// header claims before it reads the data, so a damaged
// file could ask for gigabytes. The file's structure is checked first (CheckMatV5 in
// drivers/mat_table.h, CheckMatV4 here); when a variable is damaged, the sound ones before it
// are written to a private temporary copy and only that is opened.

// MAT v4 type code M*1000 + O*100 + P*10 + T: IEEE little-endian (M 0), O 0, precision P
// (double, single, int32, int16, uint16, uint8), T full, text or sparse.
size_t V4ValueSize(int32_t type) {
  constexpr size_t kSize[] = {8, 4, 4, 2, 2, 1};
  const int m = type / 1000, o = type / 100 % 10, p = type / 10 % 10, t = type % 10;
  if (type < 0 || m != 0 || o != 0 || p > 5 || t > 2) return 0;
  return kSize[p];
}

// The bytes of a MAT v4 file (no file
// header; each variable five int32 words - type, rows,
// columns, imaginary flag, name length - then the name and the data) up to the first variable
// that does not fit; *problem says why it stopped, if before the end.
size_t CheckMatV4(std::string_view bytes, std::string* problem) {
  size_t pos = 0;
  int count = 0;
  while (pos < bytes.size()) {
    const std::string where =
        "MAT v4 variable " + std::to_string(count + 1) + " at byte " + std::to_string(pos) + ": ";
    if (bytes.size() - pos < 20) {
      *problem = where + "cut short";
      return pos;
    }
    int32_t w[5];
    for (int i = 0; i < 5; ++i) {
      w[i] = static_cast<int32_t>(
          U32(reinterpret_cast<const unsigned char*>(bytes.data()) + pos + 4 * i));
    }
    const size_t value = V4ValueSize(w[0]);
    if (value == 0 || w[1] < 0 || w[2] < 0 || (w[3] != 0 && w[3] != 1) || w[4] < 1) {
      *problem = where + "not a little-endian MAT v4 variable " + "header";
      return pos;
    }
    const unsigned __int128 data = static_cast<unsigned __int128>(w[1]) * w[2] * value * (w[3] + 1);
    const size_t left = bytes.size() - pos - 20;
    if (static_cast<size_t>(w[4]) > left || data > left - w[4]) {
      *problem = where + "claims more bytes than the file holds";
      return pos;
    }
    pos += 20 + w[4] + static_cast<size_t>(data);
    ++count;
  }
  return pos;
}

// A private temporary file holding bytes, removed when this goes.
class TempCopy {
 public:
  Status Write(std::string_view bytes, const std::string& suffix) {
    std::string name =
        (std::filesystem::temp_directory_path() / "navfuse_mat_XXXXXX").string() + suffix;
    int fd = mkstemps(name.data(), static_cast<int>(suffix.size()));
    if (fd < 0)
      return Status::Error("cannot create a temporary file in " +
                           std::filesystem::temp_directory_path().string());
    path_ = name;
    size_t done = 0;
    while (done < bytes.size()) {
      ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
      if (n <= 0) break;
      done += static_cast<size_t>(n);
    }
    close(fd);
    if (done < bytes.size()) return Status::Error("cannot write the temporary file " + path_);
    return Status::Ok();
  }
  const std::string& path() const { return path_; }
  ~TempCopy() {
    if (!path_.empty()) std::remove(path_.c_str());
  }

 private:
  std::string path_;
};

// The user's columns, or nullptr where there are none (FieldPicker then detects them).
const ColumnMap* UserColumns(const ReadOptions& options) {
  return options.columns.empty() && options.columns.mag_unit == MagUnit::kAuto ? nullptr
                                                                               : &options.columns;
}

// The file's format checked: an error for a big-endian, unknown or unreadable one; otherwise
// *good the bytes matio may read and *problem what damages the rest ("" for none).
Status CheckMatBytes(const std::string& path, const std::string& bytes, size_t* good,
                     std::string* problem) {
  const bool marked = bytes.size() >= 128 && bytes[126] == 'I' && bytes[127] == 'M';
  if (bytes.size() >= 128 && bytes[126] == 'M' && bytes[127] == 'I') {
    return Status::Error(path +
                         ": a big-endian MAT file (saved on a big-endian machine), "
                         "which navfuse does not read; save it again in MATLAB on a PC");
  }
  const unsigned version =
      marked ? static_cast<unsigned char>(bytes[124]) | static_cast<unsigned char>(bytes[125]) << 8
             : 0;
  *good = bytes.size();
  problem->clear();
  if (marked && version == 0x0100) {
    MatV5Check check = CheckMatV5(bytes, MatTableOptions{});
    if (check.good_elements == 0 && !check.problem.empty())
      return Status::Error(path + ": damaged MAT v5 file: " + check.problem);
    *good = check.good_bytes;
    *problem = check.problem;
  } else if (marked && version != 0x0200) {  // 0x0200: v7.3, an HDF5 file that HDF5 checks
    char v[8];
    std::snprintf(v, sizeof v, "0x%04x", version);
    return Status::Error(path + ": MAT file of unknown version " + v);
  } else if (!marked) {
    *good = CheckMatV4(bytes, problem);
    if (*good == 0) {
      return Status::Error(path + ": not a readable MATLAB .mat file (" +
                           (problem->empty() ? std::string("empty") : *problem) + ")");
    }
  }
  return Status::Ok();
}

// What ReadMat found: every variable ("name (class dims)"), what was read, and how many
// variables are objects of an opaque class not (yet) read.
struct MatContents {
  std::vector<std::string> found, summary;
  size_t opaque = 0;
};

// A scalar struct of equal-length fields, read as a table.
void ReadStructVariable(const std::string& path, const std::string& name, matvar_t* var,
                        const ReadOptions& options, DriveBuilder* out, MatContents* c) {
  const size_t rows = StructRowCount(var);
  if (rows == 0) return;
  std::vector<MatColumn> cols;
  const unsigned nf = Mat_VarGetNumberOfFields(var);
  char* const* names = Mat_VarGetStructFieldnames(var);
  for (unsigned i = 0; i < nf; ++i) {
    std::string field = names && names[i] ? names[i] : "field" + std::to_string(i);
    AddFieldColumns(field, Mat_VarGetStructFieldByIndex(var, i, 0), rows, 1, &cols);
  }
  std::string described;
  if (AddTable(path, name, cols, rows, UserColumns(options), out, &described))
    c->summary.push_back(name + ": struct of " + std::to_string(rows) + " rows, " + described);
}

// Every variable matio reads: structs and numeric matrices into *out, the rest counted.
void ReadMatVariables(mat_t* mat, const std::string& path, const ReadOptions& options,
                      DriveBuilder* out, MatContents* c) {
  while (true) {
    MatVarPtr var(Mat_VarReadNext(mat));
    if (!var) break;
    const std::string name = var->name ? var->name : "";
    if (var->class_type == MAT_C_OPAQUE || var->class_type == MAT_C_OBJECT) {
      ++c->opaque;
      continue;
    }
    if (name.empty() || name.rfind("__", 0) == 0) continue;  // __function_workspace__ etc.
    c->found.push_back(name + " (" + ClassText(var->class_type) + " " + DimsText(var.get()) + ")");
    if (var->class_type == MAT_C_STRUCT && NumElements(var.get()) == 1) {
      ReadStructVariable(path, name, var.get(), options, out, c);
    } else if (IsNumericClass(var->class_type)) {
      BareMatrixResult r = AddBareMatrix(path, name, var.get(), out);
      if (r.recognised) c->summary.push_back(r.what);
    }
  }
}

// MATLAB table objects, read from the file's subsystem data (drivers/mat_table.h); "; why"
// when they could not be parsed, else "".
std::string ReadMatTableObjects(const std::string& bytes, const std::string& path,
                                const ReadOptions& options, DriveBuilder* out, MatContents* c) {
  std::vector<MatTable> tables;
  Status ts = ParseMatTables(bytes, path, MatTableOptions{}, &tables);
  for (const MatTable& t : tables) {
    std::vector<MatColumn> cols;
    for (const MatTableColumn& col : t.columns) cols.push_back({col.name, col.numbers, col.texts});
    std::string described;
    if (!AddTable(path, t.var, cols, t.rows, UserColumns(options), out, &described)) continue;
    c->summary.push_back(t.var + ": table of " + std::to_string(t.rows) + " rows, " + described);
    for (const std::string& n : t.notes) out->Note(path + ": " + n);
    --c->opaque;
  }
  return ts.ok() ? "" : "; " + ts.message();
}

// The error for a file of which nothing was read: its objects' class, or its variables.
Status NothingRead(const std::string& path, const std::string& bytes, const MatContents& c,
                   const std::string& table_error) {
  if (c.opaque > 0) {
    std::string cls = "table";
    std::string var;
    for (const OpaqueVar& v : FindOpaqueVars(bytes)) {
      if (v.class_name != "?") {
        cls = v.class_name;
        var = v.name;
        break;
      }
    }
    if (cls == "table" || cls == "timetable") {
      return Status::Error(
          path + ": holds a MATLAB " + cls + " object" + (var.empty() ? "" : " '" + var + "'") +
          " (opaque MCOS class) whose columns navfuse could not use" + table_error +
          "; in MATLAB save it with table2struct(T, 'ToScalar', true) or "
          "export it with writetable to CSV");
    }
    return Status::Error(path + ": holds a MATLAB object of class '" + cls + "'" +
                         (var.empty() ? "" : " ('" + var + "')") +
                         " (opaque MCOS class), which navfuse cannot read; save its data as "
                         "numeric arrays or a struct of arrays");
  }
  std::string list;
  for (const std::string& f : c.found) list += (list.empty() ? "" : ", ") + f;
  return Status::Error(path + ": no IMU or GPS data recognised in the .mat file (variables: " +
                       (list.empty() ? std::string("none") : list) + ")");
}

}  // namespace

Status ReadMat(const std::string& path, const ReadOptions& options, DriveBuilder* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t good = 0;
  std::string problem;
  if (Status st = CheckMatBytes(path, bytes, &good, &problem); !st.ok()) return st;
  TempCopy copy;
  if (!problem.empty()) {
    Status st = copy.Write(std::string_view(bytes).substr(0, good), ".mat");
    if (!st.ok()) return Status::Error(path + ": " + st.message());
    out->Note(path + ": damaged from byte " + std::to_string(good) + " (" + problem +
              "); the variables before it are read");
  }
  mat_t* mat = Mat_Open(problem.empty() ? path.c_str() : copy.path().c_str(), MAT_ACC_RDONLY);
  if (mat == nullptr) return Status::Error(path + ": not a readable MATLAB .mat file");
  MatContents c;
  ReadMatVariables(mat, path, options, out, &c);
  Mat_Close(mat);
  const std::string table_error =
      c.opaque > 0 ? ReadMatTableObjects(bytes, path, options, out, &c) : "";
  if (c.summary.empty()) return NothingRead(path, bytes, c, table_error);
  out->AddSource(path);
  for (const std::string& s : c.summary) out->Note(path + ": " + s);
  if (c.opaque > 0) {
    out->Note(path + ": skipped " + std::to_string(c.opaque) +
              " MATLAB object(s) of an opaque class that navfuse cannot read");
  }
  return Status::Ok();
}

// --- Handedness of the GPS track against the gyro -----------------------------------------

namespace {

constexpr double kEarthRadiusM = 6371000.0;
constexpr double kMinSpeedMS = 3.0;          // course is noise below this
constexpr double kMaxFixGapS = 3.0;          // pairs of fixes further apart are not differenced
constexpr double kMaxCourseRate = 1.5;       // rad/s; larger is a GPS jump, not a turn
constexpr size_t kMinPairs = 20;             // course-rate samples needed for a verdict
constexpr double kMirrorCorrelation = -0.5;  // at or below: the track is mirrored
constexpr double kSameCorrelation = 0.5;     // at or above: the handedness agrees

double WrapPi(double a) { return std::remainder(a, 2 * M_PI); }

// Turns the hemisphere letter E into W in a GGA (field 5) or RMC (field 6) sentence and renews
// its checksum. Returns false if the text is not such a sentence with an east longitude.
bool FlipEastToWest(std::string* text) {
  if (text->size() < 7 || (*text)[0] != '$') return false;
  const std::string type = text->substr(3, 3);
  int field = type == "GGA" ? 5 : type == "RMC" ? 6 : -1;
  if (field < 0) return false;
  size_t star = text->rfind('*');
  std::string body = text->substr(1, star == std::string::npos ? std::string::npos : star - 1);
  size_t pos = 0;
  for (int i = 0; i < field && pos != std::string::npos; ++i) {
    pos = body.find(',', pos);
    if (pos != std::string::npos) ++pos;
  }
  if (pos == std::string::npos || pos >= body.size()) return false;
  if (body[pos] != 'E') return false;
  body[pos] = 'W';
  *text = WithChecksum("$" + body);
  return true;
}

}  // namespace

HandednessResult GpsHandedness(const Drive& drive) {
  HandednessResult res;
  if (drive.gps.size() < 3 || drive.imu.size() < 10) return res;
  // The gyro's z is down (positive: right turn) when at rest accel z is about -g.
  std::vector<double> az;
  for (const ImuSample& s : drive.imu) az.push_back(s.accel_m_s2.z());
  const double az_median = Median(az);
  const double gyro_sign = az_median > 5 ? -1.0 : 1.0;

  std::vector<double> t_imu(drive.imu.size()), cum(drive.imu.size() + 1, 0.0);
  for (size_t i = 0; i < drive.imu.size(); ++i) {
    t_imu[i] = drive.imu[i].t_s;
    double w = drive.imu[i].gyro_rad_s.z();
    cum[i + 1] = cum[i] + (std::isfinite(w) ? w : 0.0);
  }
  const GpsFix& o = drive.gps.front();
  const double cos_lat = std::cos(o.lat_deg * M_PI / 180);
  struct Segment {
    double t_mid, course;
  };
  std::vector<Segment> seg;
  for (size_t i = 0; i + 1 < drive.gps.size(); ++i) {
    const GpsFix& a = drive.gps[i];
    const GpsFix& b = drive.gps[i + 1];
    const double dt = b.t_s - a.t_s;
    if (!(dt > 0.2 && dt <= kMaxFixGapS)) continue;
    const double de = (b.lon_deg - a.lon_deg) * M_PI / 180 * cos_lat * kEarthRadiusM;
    const double dn = (b.lat_deg - a.lat_deg) * M_PI / 180 * kEarthRadiusM;
    if (std::hypot(de, dn) / dt < kMinSpeedMS) continue;
    seg.push_back({0.5 * (a.t_s + b.t_s), std::atan2(de, dn)});
  }
  std::vector<double> gps_rate, gyro_rate;
  for (size_t i = 0; i + 1 < seg.size(); ++i) {
    const double dt = seg[i + 1].t_mid - seg[i].t_mid;
    if (!(dt > 0.2 && dt <= kMaxFixGapS)) continue;
    const double rate = WrapPi(seg[i + 1].course - seg[i].course) / dt;
    if (std::abs(rate) > kMaxCourseRate) continue;
    size_t lo = std::lower_bound(t_imu.begin(), t_imu.end(), seg[i].t_mid) - t_imu.begin();
    size_t hi = std::lower_bound(t_imu.begin(), t_imu.end(), seg[i + 1].t_mid) - t_imu.begin();
    if (hi < lo + 3) continue;
    gps_rate.push_back(rate);
    gyro_rate.push_back(gyro_sign * (cum[hi] - cum[lo]) / static_cast<double>(hi - lo));
  }
  res.pairs = gps_rate.size();
  if (res.pairs < kMinPairs) return res;
  const double n = static_cast<double>(res.pairs);
  double mx = 0, my = 0;
  for (size_t i = 0; i < res.pairs; ++i) {
    mx += gps_rate[i] / n;
    my += gyro_rate[i] / n;
  }
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < res.pairs; ++i) {
    sxy += (gps_rate[i] - mx) * (gyro_rate[i] - my);
    sxx += (gps_rate[i] - mx) * (gps_rate[i] - mx);
    syy += (gyro_rate[i] - my) * (gyro_rate[i] - my);
  }
  if (!(sxx > 0 && syy > 0)) return res;
  res.correlation = sxy / std::sqrt(sxx * syy);
  res.decided = res.correlation <= kMirrorCorrelation || res.correlation >= kSameCorrelation;
  res.mirrored = res.correlation <= kMirrorCorrelation;
  return res;
}

void CheckGpsHandedness(Drive* drive) {
  // The verdict replaces the "unverified" notes, so that a drive log written from this drive
  // does not ask again.
  auto& notes = drive->notes;
  std::vector<std::string> saved = notes;
  const size_t before = notes.size();
  notes.erase(std::remove_if(
                  notes.begin(), notes.end(),
                  [](const std::string& n) { return n.rfind(kLongitudeSignUnverified, 0) == 0; }),
              notes.end());
  if (notes.size() == before) return;
  HandednessResult h = GpsHandedness(*drive);
  if (!h.decided) {
    // Still unverified: keep the readers' notes (a later read with the IMU may decide).
    notes = std::move(saved);
    return;
  }
  char corr[64];
  std::snprintf(corr, sizeof corr, "%.2f over %zu turn samples", h.correlation, h.pairs);
  if (!h.mirrored) {
    drive->notes.push_back(std::string("longitude sign confirmed: GPS course rate and gyro z ") +
                           "agree, correlation " + corr);
    return;
  }
  size_t flipped = 0;
  for (GpsFix& f : drive->gps) {
    if (f.lon_deg > 0) {
      f.lon_deg = -f.lon_deg;
      ++flipped;
    }
  }
  for (LogLine& l : drive->lines) {
    if (l.stream != Stream::kGps) continue;
    FlipEastToWest(&l.text);
  }
  drive->notes.push_back("longitude sign flipped to west on " + std::to_string(flipped) +
                         " fixes: the GPS track turned opposite to gyro z (mirror image), "
                         "correlation " +
                         corr);
}

}  // namespace navfuse
