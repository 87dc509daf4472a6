// CSV exported from bags, in the dialects users have: a header row of field names (flat
// "gyro_x", bagpy "IMU.angular_velocity.x", `rostopic echo -p` "%time,field.header.stamp"), or no
// header at all with the raw sentence split on commas at the end of each row. The reader only
// splits rows into named cells; FieldPicker decides what the names mean.
//
// Parsing follows RFC 4180 (quoted cells, "" escapes, line breaks inside quotes) and tolerates
// what real exports contain: CRLF or LF, blank lines between rows, a UTF-8 BOM, a truncated last
// line. A row with the wrong number of cells is rejected with its line number.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>

#include "drivers/decimal.h"
#include "drivers/readers.h"
#include "drivers/text_file.h"

namespace navfuse {
namespace {

// A quoted cell may hold a line break (bagpy keeps the sentence's "\r\n"); more than this many
// means an unterminated quote, which must not swallow the rest of the file.
constexpr int kMaxQuotedLineBreaks = 4;
// Unix time bounds used to recognise a time column by its values (1979 .. 2128).
constexpr double kUnixMinS = 3e8;
constexpr double kUnixMaxS = 5e9;
// How many column names an error message lists.
constexpr size_t kNamesInMessage = 8;

// std::isspace of the "C" locale (navfuse sets no other), without a call per byte.
bool IsSpace(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }

struct CsvRecord {
  std::vector<std::string> cells;
  size_t n = 0;               // cells in use (cells is reused between rows)
  int64_t line = 0;           // 1-based physical line where the record starts
  size_t begin = 0, end = 0;  // byte span in the file, for reject texts
  std::string error;          // non-empty: malformed record (unterminated quote)
  bool terminated = true;     // false: the file ended without a line break
};

// Splits the file into records. Blank records are skipped.
class CsvScanner {
 public:
  explicit CsvScanner(std::string_view data) : data_(data) {}

  bool Next(CsvRecord* r) {
    while (pos_ < data_.size()) {
      if (ReadOne(r)) return true;
    }
    return false;
  }

 private:
  std::string& Cell(CsvRecord* r) {
    if (r->n == r->cells.size()) r->cells.emplace_back();
    std::string& c = r->cells[r->n++];
    c.clear();
    return c;
  }

  // Consumes a line break at pos_ (LF, CRLF or lone CR); true if there was one.
  bool EatLineBreak() {
    if (pos_ >= data_.size()) return false;
    if (data_[pos_] == '\n') {
      ++pos_;
      ++line_;
      return true;
    }
    if (data_[pos_] == '\r') {
      ++pos_;
      if (pos_ < data_.size() && data_[pos_] == '\n') ++pos_;
      ++line_;
      return true;
    }
    return false;
  }

  // Reads one record; false if it was blank.
  bool ReadOne(CsvRecord* r) {
    r->n = 0;
    r->error.clear();
    r->line = line_;
    r->begin = pos_;
    r->terminated = true;
    const size_t size = data_.size();
    bool any_content = false;
    std::string* cell = &Cell(r);
    while (true) {
      if (pos_ >= size) {
        r->terminated = false;
        break;
      }
      char ch = data_[pos_];
      if (ch == '\n' || ch == '\r') {
        r->end = pos_;
        EatLineBreak();
        break;
      }
      if (ch == ',') {
        any_content = true;
        ++pos_;
        cell = &Cell(r);
        continue;
      }
      if (ch == '"' && cell->empty()) {
        any_content = true;
        if (!ReadQuoted(r, cell)) return true;
        continue;
      }
      // Unquoted run up to the next separator or line break.
      size_t stop = pos_;
      while (stop < size && data_[stop] != ',' && data_[stop] != '\n' && data_[stop] != '\r')
        ++stop;
      cell->append(data_.data() + pos_, stop - pos_);
      if (!any_content) {
        for (size_t i = pos_; i < stop; ++i) {
          if (!IsSpace(data_[i])) any_content = true;
        }
      }
      pos_ = stop;
    }
    if (!r->terminated) r->end = size;
    return any_content;
  }

  // pos_ is at the opening quote. Reads to the closing quote (and any stray text after it up to
  // the separator). On an unterminated quote, fills r->error and resumes after the record's
  // first physical line.
  bool ReadQuoted(CsvRecord* r, std::string* cell) {
    const size_t open = pos_;
    const int64_t open_line = line_;
    ++pos_;
    int breaks = 0;
    const size_t size = data_.size();
    while (pos_ < size) {
      char ch = data_[pos_];
      if (ch == '"') {
        if (pos_ + 1 < size && data_[pos_ + 1] == '"') {
          cell->push_back('"');
          pos_ += 2;
          continue;
        }
        ++pos_;
        // Lenient: text between the closing quote and the separator is kept.
        while (pos_ < size && data_[pos_] != ',' && data_[pos_] != '\n' && data_[pos_] != '\r') {
          cell->push_back(data_[pos_++]);
        }
        return true;
      }
      if (ch == '\n' || ch == '\r') {
        if (++breaks > kMaxQuotedLineBreaks) break;
        if (ch == '\r' && pos_ + 1 < size && data_[pos_ + 1] == '\n') {
          cell->append("\r\n");
          pos_ += 2;
        } else {
          cell->push_back(ch);
          ++pos_;
        }
        ++line_;
        continue;
      }
      cell->push_back(ch);
      ++pos_;
    }
    // Unterminated: give up on this record, resume at the line after the quote opened.
    r->error = pos_ >= size ? "truncated row (unterminated quote at the end of the file)"
                            : "unterminated quote";
    size_t resume = open;
    while (resume < size && data_[resume] != '\n' && data_[resume] != '\r') ++resume;
    r->end = resume;
    pos_ = resume;
    line_ = open_line;
    EatLineBreak();
    return false;
  }

  std::string_view data_;
  size_t pos_ = 0;
  int64_t line_ = 1;
};

std::string_view Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && IsSpace(s[b])) ++b;
  while (e > b && IsSpace(s[e - 1])) --e;
  return s.substr(b, e - b);
}

// A whole cell as a number (leading '+' and surrounding blanks allowed), else nullopt.
bool ParseNumber(std::string_view s, double* v) {
  s = Trim(s);
  if (s.empty()) return false;
  if (s[0] == '+') s.remove_prefix(1);
  if (s.empty() || s[0] == '+' || (s[0] == '-' && s.size() == 1)) return false;
  if (ReadPlainDecimal(s, v)) return true;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool IsInteger(std::string_view s) {
  s = Trim(s);
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool StartsWithDollar(std::string_view s) {
  s = Trim(s);
  return !s.empty() && s[0] == '$';
}

// Index of the first cell that opens a sentence, or -1.
int SentenceCell(const CsvRecord& r) {
  for (size_t i = 0; i < r.n; ++i) {
    if (StartsWithDollar(r.cells[i])) return static_cast<int>(i);
  }
  return -1;
}

// Re-joins cells [from, r.n) with ',' into cell `from`: recovers a sentence split on commas.
void JoinTail(CsvRecord* r, size_t from) {
  if (from >= r->n) return;
  std::string& s = r->cells[from];
  for (size_t i = from + 1; i < r->n; ++i) {
    s.push_back(',');
    s += r->cells[i];
  }
  r->n = from + 1;
}

// Joins cells [from, from + count) into cell `from`, shifting the rest down.
void JoinRange(CsvRecord* r, size_t from, size_t count) {
  if (count <= 1) return;
  std::string& s = r->cells[from];
  for (size_t i = from + 1; i < from + count; ++i) {
    s.push_back(',');
    s += r->cells[i];
  }
  for (size_t i = from + count; i < r->n; ++i) std::swap(r->cells[i - count + 1], r->cells[i]);
  r->n -= count - 1;
}

std::string RecordText(std::string_view data, const CsvRecord& r) {
  return std::string(data.substr(r.begin, std::min<size_t>(r.end - r.begin, 200)));
}

std::string FirstNames(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < kNamesInMessage; ++i) {
    if (i) s += ", ";
    s += names[i].empty() ? std::string("''") : names[i];
  }
  if (names.size() > kNamesInMessage) s += ", ...";
  return s;
}

std::string BaseName(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Binary data: NUL bytes or many control characters near the start.
bool LooksBinary(std::string_view data, size_t* offset) {
  const size_t n = std::min<size_t>(data.size(), 1 << 16);
  size_t control = 0;
  for (size_t i = 0; i < n; ++i) {
    unsigned char c = static_cast<unsigned char>(data[i]);
    if (c == 0) {
      *offset = i;
      return true;
    }
    if (c < 32 && c != '\n' && c != '\r' && c != '\t' && c != '\f') {
      if (++control == 1) *offset = i;
    }
  }
  return control * 100 > n;  // more than 1% control bytes
}

enum class Dialect { kHeader, kRostopic, kHeaderless };

// The file's text in *data and, past a UTF-8 byte order mark, in *view; an error for a file
// that is missing, empty or binary.
Status CsvText(const std::string& path, std::string* data, std::string_view* view) {
  if (!ReadWholeFile(path, data)) return Status::Error(path + ": cannot open file");
  *view = std::string_view(*data);
  if (view->size() >= 3 && std::memcmp(view->data(), "\xEF\xBB\xBF", 3) == 0)
    view->remove_prefix(3);
  if (Trim(*view).empty()) return Status::Error(path + ": empty file");
  size_t bad_offset = 0;
  if (LooksBinary(*view, &bad_offset)) {
    return Status::Error(path + ": binary data (byte " + std::to_string(bad_offset) +
                         "), not a CSV text file");
  }
  return Status::Ok();
}

// What the first record says of the file: its dialect, its column names and (headerless)
// where the split sentence starts; map is the user's columns with the headerless receive time
// added.
struct CsvLayout {
  Dialect dialect = Dialect::kHeader;
  std::vector<std::string> names;
  ColumnMap map;
  int sentence_cell = -1;  // headerless: where the split sentence starts
};

// A headerless row's leading cells before its sentence are the receive time: sec + nsec,
// seconds, or nanoseconds.
void HeaderlessTime(const CsvRecord& rec, int sentence_cell, ColumnMap* map) {
  double c0 = kNaN, c1 = kNaN;
  const bool n0 = rec.n > 0 && ParseNumber(rec.cells[0], &c0);
  const bool n1 = rec.n > 1 && ParseNumber(rec.cells[1], &c1);
  if (n0 && IsInteger(rec.cells[0]) && c0 >= kUnixMinS && c0 <= kUnixMaxS && n1 &&
      IsInteger(rec.cells[1]) && c1 >= 0 && c1 < 1e9 && sentence_cell >= 2) {
    map->role_to_column["t_sec"] = "col1";
    map->role_to_column["t_nsec"] = "col2";
  } else if (n0 && c0 >= kUnixMinS && c0 <= kUnixMaxS) {
    map->role_to_column["t"] = "col1";
  } else if (n0 && c0 >= kUnixMinS * 1e9 && c0 <= kUnixMaxS * 1e9) {
    map->role_to_column["t_ns"] = "col1";
  }
}

CsvLayout DetectLayout(const CsvRecord& rec, const ReadOptions& options) {
  CsvLayout l;
  l.map = options.columns;
  // A header is a first row with no number and no sentence in it.
  bool header = true;
  for (size_t i = 0; i < rec.n; ++i) {
    double v;
    if (ParseNumber(rec.cells[i], &v) || StartsWithDollar(rec.cells[i])) header = false;
  }
  if (header) {
    for (size_t i = 0; i < rec.n; ++i) l.names.emplace_back(Trim(rec.cells[i]));
    if (!l.names.empty() && l.names[0] == "%time") l.dialect = Dialect::kRostopic;
    for (std::string& n : l.names) {
      if (n.rfind("field.", 0) == 0) n.erase(0, 6);
    }
    return l;
  }
  l.dialect = Dialect::kHeaderless;
  l.sentence_cell = SentenceCell(rec);
  const size_t width = l.sentence_cell >= 0 ? static_cast<size_t>(l.sentence_cell) : rec.n;
  for (size_t i = 0; i < width; ++i) l.names.push_back("col" + std::to_string(i + 1));
  if (l.sentence_cell >= 0) l.names.push_back("raw");
  // Users name headerless columns by 1-based number ("t=1") or as "col1".
  auto& roles = l.map.role_to_column;
  for (auto& [role, column] : roles) {
    if (IsInteger(column)) column = "col" + column;
  }
  const bool user_time = roles.count("t") || roles.count("t_sec") || roles.count("t_ns");
  if (l.sentence_cell >= 0 && !user_time) HeaderlessTime(rec, l.sentence_cell, &l.map);
  if (l.sentence_cell >= 0 && !roles.count("sentence")) roles["sentence"] = "raw";
  return l;
}

// The record fitted to the columns (a sentence split on its commas joined again), or why it
// does not fit (empty when it does).
std::string FitRecord(const CsvLayout& l, CsvRecord* rec) {
  if (l.dialect == Dialect::kHeaderless) {
    if (l.sentence_cell >= 0) {
      const int at = SentenceCell(*rec);
      if (at != l.sentence_cell)
        return at < 0 ? std::string(rec->terminated ? "no sentence in the row"
                                                    : "truncated row (no sentence)")
                      : "wrong number of cells before the sentence: " + std::to_string(at) +
                            ", first row has " + std::to_string(l.sentence_cell);
      JoinTail(rec, static_cast<size_t>(at));
    }
  } else if (rec->n > l.names.size()) {
    // Where a header names a sentence column, a row whose unquoted sentence was split on
    // commas is re-joined there.
    const int at = SentenceCell(*rec);
    if (at >= 0 && static_cast<size_t>(at) < l.names.size())
      JoinRange(rec, static_cast<size_t>(at), rec->n - l.names.size() + 1);
  }
  if (rec->n == l.names.size()) return "";
  return std::string(rec->terminated ? "" : "truncated row: ") +
         "wrong number of cells: " + std::to_string(rec->n) + ", expected " +
         std::to_string(l.names.size());
}

// The record's cells as FieldPicker takes them: numbers, text, or nothing where the picker
// reads no role from the field and it holds no sentence.
void RecordValues(const CsvRecord& rec, const std::vector<bool>& read_field,
                  std::vector<FieldValue>* values) {
  for (size_t i = 0; i < rec.n; ++i) {
    FieldValue& v = (*values)[i];
    const std::string& cell = rec.cells[i];
    v.number = kNaN;
    v.text.clear();
    v.is_text = false;
    if (!read_field[i] && cell.find('$') == std::string::npos) continue;
    double x;
    if (ParseNumber(cell, &x)) {
      v.number = x;  // FieldPicker reads ns, us or s time columns by magnitude
    } else if (!Trim(cell).empty()) {
      v.is_text = true;
      v.text = cell;
    }
  }
}

}  // namespace

Status ReadCsv(const std::string& path, const ReadOptions& options, DriveBuilder* out) {
  std::string data;
  std::string_view view;
  if (Status st = CsvText(path, &data, &view); !st.ok()) return st;
  CsvScanner scanner(view);
  CsvRecord rec;
  // The first record decides the dialect; skip a malformed one.
  bool have_first = false;
  while (scanner.Next(&rec)) {
    if (rec.error.empty()) {
      have_first = true;
      break;
    }
  }
  if (!have_first) return Status::Error(path + ": no CSV rows found");
  const CsvLayout layout = DetectLayout(rec, options);
  const std::vector<std::string>& names = layout.names;

  // A map holding only mag_unit still goes to FieldPicker, which then detects the columns.
  const ColumnMap& map = layout.map;
  const ColumnMap* user = map.empty() && map.mag_unit == MagUnit::kAuto ? nullptr : &map;
  FieldPicker picker(names, BaseName(path), user);
  if (picker.kind() == FieldPicker::Kind::kNothing) {
    return Status::Error(path + ": CSV columns not recognised (" + FirstNames(names) +
                         "); name them with --columns role=column,...");
  }
  out->AddSource(path);
  const size_t rows_in_file = static_cast<size_t>(std::count(view.begin(), view.end(), '\n')) + 1;
  out->Reserve(rows_in_file,
               picker.numeric_kind() == FieldPicker::Kind::kImuNumbers ? rows_in_file : 0);
  const char* dialect_name = layout.dialect == Dialect::kRostopic     ? "rostopic echo -p"
                             : layout.dialect == Dialect::kHeaderless ? "no header row"
                                                                      : "header row";
  out->Note(path + ": CSV (" + dialect_name + "), " + picker.Describe());

  std::vector<FieldValue> values(names.size());
  std::vector<bool> read_field(names.size());
  for (size_t i = 0; i < names.size(); ++i) read_field[i] = picker.ReadsField(i);
  bool pending = layout.dialect == Dialect::kHeaderless;  // a headerless first record is data
  int64_t rows = 0;
  SourceRef where{path, 0};
  while (pending || scanner.Next(&rec)) {
    pending = false;
    ++rows;
    where.line = rec.line;
    std::string reason = rec.error.empty() ? FitRecord(layout, &rec) : rec.error;
    if (!reason.empty()) {
      out->Reject(where, reason, RecordText(view, rec));
      continue;
    }
    RecordValues(rec, read_field, &values);
    picker.Add(values, 0, where, out);
  }
  if (rows == 0) return Status::Error(path + ": CSV has a header row but no data rows");
  return Status::Ok();
}

}  // namespace navfuse
