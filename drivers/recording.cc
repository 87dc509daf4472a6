#include "drivers/recording.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "drivers/drive_builder.h"
#include "drivers/drive_log.h"
#include "drivers/pending_read.h"
#include "drivers/readers.h"

namespace fs = std::filesystem;

namespace navfuse {
namespace {

std::string Head(const std::string& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(in.gcount()));
  return s;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool StartsWith(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

// Text that is mostly printable: a candidate for the text formats.
bool LooksText(const std::string& head) {
  if (head.empty()) return false;
  size_t bad = 0;
  for (unsigned char c : head) {
    if (c == 0) return false;
    if (c < 0x09 || (c > 0x0D && c < 0x20) || c == 0x7F) ++bad;
  }
  return bad * 50 < head.size();
}

Format DetectTextFormat(const std::string& text, const std::string& path) {
  if (StartsWith(text, kDriveLogMagic)) return Format::kDriveLog;
  // Look at the first non-empty lines: sentence-per-line text, or comma-separated rows.
  size_t sentence_lines = 0, csv_lines = 0, lines = 0;
  size_t pos = 0;
  while (pos < text.size() && lines < 20) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // the last, maybe cut, line is not judged
    std::string_view l(text.data() + pos, nl - pos);
    pos = nl + 1;
    if (l.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    ++lines;
    size_t dollar = l.find('$');
    size_t commas = std::count(l.begin(), l.end(), ',');
    // A sentence line: '$' within the first few fields (after an optional timestamp).
    size_t commas_before =
        dollar == std::string_view::npos ? commas : std::count(l.begin(), l.begin() + dollar, ',');
    if (dollar != std::string_view::npos && commas_before <= 1 && dollar < 48) {
      ++sentence_lines;
    } else if (commas >= 2) {
      ++csv_lines;
    }
  }
  if (lines == 0) {
    // One line without a newline, or nothing: judge by what is there.
    if (text.find('$') != std::string::npos) return Format::kTextLog;
    if (std::count(text.begin(), text.end(), ',') >= 2) return Format::kCsv;
    return Format::kUnknown;
  }
  if (sentence_lines * 2 > lines) return Format::kTextLog;
  if (csv_lines * 2 > lines) return Format::kCsv;
  std::string ext = Lower(fs::path(path).extension().string());
  if (ext == ".csv") return Format::kCsv;
  if (sentence_lines > 0) return Format::kTextLog;
  return Format::kUnknown;
}

Status ReadOneFile(const std::string& path, Format f, const ReadOptions& options,
                   DriveBuilder* out) {
  switch (f) {
    case Format::kDriveLog:
      return ReadDriveLog(path, out);
    case Format::kTextLog:
      return ReadTextLog(path, options, out);
    case Format::kCsv:
      return ReadCsv(path, options, out);
    case Format::kRos1Bag:
      return ReadRos1Bag(path, options, out);
    case Format::kRos2Sqlite:
      return ReadRos2Sqlite(path, options, out);
    case Format::kMcap:
      return ReadMcap(path, options, out);
    case Format::kMat:
      return ReadMat(path, options, out);
    case Format::kUnknown:
      break;
  }
  return Status::Error(path +
                       ": not a recording navfuse knows (drive log, NMEA/VN-100 text, "
                       "CSV, ROS 1 bag, ROS 2 .db3/.mcap, MATLAB .mat)");
}

// The data files of a ROS 2 bag folder: those metadata.yaml lists, else the .db3/.mcap inside.
Status Ros2BagFiles(const fs::path& dir, std::vector<std::string>* files) {
  std::ifstream meta(dir / "metadata.yaml");
  std::string line;
  std::vector<std::string> listed;
  bool in_list = false;
  while (std::getline(meta, line)) {
    std::string t = line.substr(line.find_first_not_of(" \t") == std::string::npos
                                    ? line.size()
                                    : line.find_first_not_of(" \t"));
    if (StartsWith(t, "relative_file_paths:")) {
      in_list = true;
      continue;
    }
    if (in_list) {
      if (StartsWith(t, "- ")) {
        std::string name = t.substr(2);
        while (!name.empty() && (name.back() == ' ' || name.back() == '\r')) name.pop_back();
        if (name.size() >= 2 && (name.front() == '"' || name.front() == '\'')) {
          name = name.substr(1, name.size() - 2);
        }
        listed.push_back(name);
      } else {
        in_list = false;
      }
    }
  }
  std::vector<std::string> missing;
  for (const auto& name : listed) {
    fs::path p = dir / name;
    if (fs::is_regular_file(p)) {
      files->push_back(p.string());
    } else {
      missing.push_back(name);
    }
  }
  if (listed.empty()) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir)) {
      std::string ext = Lower(e.path().extension().string());
      if (e.is_regular_file() && (ext == ".db3" || ext == ".mcap")) found.push_back(e.path());
    }
    std::sort(found.begin(), found.end());
    files->insert(files->end(), found.begin(), found.end());
  }
  if (files->empty()) {
    std::string what = missing.empty() ? std::string("no .db3 or .mcap file")
                                       : "its data file " + missing.front() + " is missing";
    return Status::Error(dir.string() + ": a ROS 2 bag folder (metadata.yaml) but " + what);
  }
  return Status::Ok();
}

// Files of a folder that look like recordings, recursively, sorted by path.
void CollectFolder(const fs::path& dir, std::vector<std::string>* files, int depth) {
  if (depth > 4) return;
  std::vector<fs::path> entries;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  for (const auto& p : entries) {
    if (fs::is_directory(p)) {
      if (fs::exists(p / "metadata.yaml")) {
        files->push_back(p.string());  // a ROS 2 bag, read as one
      } else {
        CollectFolder(p, files, depth + 1);
      }
    } else if (fs::is_regular_file(p)) {
      files->push_back(p.string());
    }
  }
}

}  // namespace

const char* FormatName(Format f) {
  switch (f) {
    case Format::kDriveLog:
      return "navfuse drive log";
    case Format::kTextLog:
      return "NMEA/VN-100 text";
    case Format::kCsv:
      return "CSV";
    case Format::kRos1Bag:
      return "ROS 1 bag";
    case Format::kRos2Sqlite:
      return "ROS 2 bag (sqlite3)";
    case Format::kMcap:
      return "ROS 2 bag (MCAP)";
    case Format::kMat:
      return "MATLAB .mat";
    case Format::kUnknown:
      break;
  }
  return "unknown";
}

Format DetectFormat(const std::string& path) {
  std::string head = Head(path, 8192);
  if (StartsWith(head, "#ROSBAG V2.0")) return Format::kRos1Bag;
  if (StartsWith(head, std::string("\x89MCAP", 5))) return Format::kMcap;
  if (StartsWith(head, std::string("SQLite format 3\0", 16))) return Format::kRos2Sqlite;
  if (StartsWith(head, "MATLAB 5.0 MAT-file") || StartsWith(head, "MATLAB 7.3 MAT-file"))
    return Format::kMat;
  // A file header is absent from MAT v4 files (save -v4), so they are known by their name;
  // ReadMat checks the content.
  if (Lower(fs::path(path).extension().string()) == ".mat") return Format::kMat;
  if (StartsWith(head, "\xEF\xBB\xBF")) head.erase(0, 3);  // UTF-8 byte order mark
  if (!LooksText(head)) return Format::kUnknown;
  return DetectTextFormat(head, path);
}

Status CollectInputs(const std::vector<std::string>& paths, std::vector<InputUnit>* units) {
  if (paths.empty()) return Status::Error("no recording given");
  for (const auto& arg : paths) {
    fs::path p(arg);
    std::error_code ec;
    if (!fs::exists(p, ec)) return Status::Error(arg + ": no such file or folder");
    if (!fs::is_directory(p)) {
      units->push_back({arg, {arg}, false, "", arg});
      continue;
    }
    if (fs::exists(p / "metadata.yaml")) {
      InputUnit u{arg, {}, false, "", arg};
      Status st = Ros2BagFiles(p, &u.files);
      if (!st.ok()) return st;
      units->push_back(u);
      continue;
    }
    std::vector<std::string> files;
    CollectFolder(p, &files, 0);
    size_t first = units->size();
    for (const auto& f : files) {
      InputUnit u{f, {}, true, "", arg};
      if (fs::is_directory(f)) {  // a ROS 2 bag inside the folder
        Status st = Ros2BagFiles(f, &u.files);
        if (!st.ok()) u.skip_note = st.message() + " (skipped)";
      } else {
        u.files.push_back(f);
      }
      units->push_back(u);
    }
    if (units->size() == first) return Status::Error(arg + ": an empty folder");
  }
  return Status::Ok();
}

namespace {

const char* ArchiveKind(const std::string& path) {
  const std::string head = Head(path, 512);
  if (StartsWith(head, "PK\x03\x04") || StartsWith(head, "PK\x05\x06")) return "a zip archive";
  if (StartsWith(head, "\x1f\x8b")) return "a gzip archive";
  if (StartsWith(head, "BZh")) return "a bzip2 archive";
  if (StartsWith(head, std::string("\xFD"
                                   "7zXZ\0",
                                   6)))
    return "an xz archive";
  if (StartsWith(head, "7z\xBC\xAF\x27\x1C")) return "a 7-Zip archive";
  if (StartsWith(head, "Rar!")) return "a RAR archive";
  if (StartsWith(head, "\x28\xB5\x2F\xFD")) return "a zstd archive";
  if (head.size() >= 262 && head.compare(257, 5, "ustar") == 0) return "a tar archive";
  return nullptr;
}

bool IsDocument(const std::string& path) {
  static const std::set<std::string> kDocExt = {
      ".md", ".markdown", ".rst", ".pdf",  ".html", ".htm", ".png",   ".jpg",  ".jpeg", ".svg",
      ".py", ".m",        ".sh",  ".json", ".yaml", ".yml", ".ipynb", ".docx", ".tex",  ".gif"};
  const fs::path p(path);
  const std::string name = Lower(p.filename().string());
  return kDocExt.count(Lower(p.extension().string())) > 0 || StartsWith(name, "readme") ||
         StartsWith(name, "license") || StartsWith(name, "copying");
}

Status ReadInputUnit(const InputUnit& unit, const ReadOptions& options, DriveBuilder* builder,
                     Drive* drive, bool* used) {
  *used = false;
  const std::string name = fs::path(unit.path).filename().string();
  if (!unit.skip_note.empty()) {
    builder->Note(unit.skip_note);
    return Status::Ok();
  }
  std::error_code ec;
  for (const auto& file : unit.files) {
    Format f = DetectFormat(file);
    if (f == Format::kUnknown || (unit.from_folder && IsDocument(file))) {
      const char* archive = ArchiveKind(file);
      if (unit.from_folder) {
        builder->Note("skipped " + name + ": " +
                      (archive ? std::string(archive) + "; unpack it to read what it holds"
                       : IsDocument(file) || LooksText(Head(file, 8192))
                           ? std::string("text, not a recording")
                           : std::string("not a recording navfuse knows")));
        continue;
      }
      if (archive)
        return Status::Error(file + ": " + archive + "; unpack it and give the files it holds");
      if (fs::file_size(file, ec) == 0) return Status::Error(file + ": empty file");
      return ReadOneFile(file, f, options, builder);
    }
    size_t before = builder->accepted();
    size_t rejects_before = drive->rejects.size();
    Status st = ReadOneFile(file, f, options, builder);
    if (!st.ok()) {
      if (!unit.from_folder) return st;
      builder->Note(st.message() + " (skipped)");
      continue;
    }
    if (f != Format::kDriveLog) builder->AddOrigin(file + " (" + FormatName(f) + ")");
    if (builder->accepted() == before && !unit.from_folder) {
      // Nothing usable in a file the user named: say why, with the first rejected line.
      if (drive->rejects.size() > rejects_before) {
        const RejectedLine& r = drive->rejects[rejects_before];
        return Status::Error(file + ":" + std::to_string(r.line) +
                             ": no usable VN-100 or GPS "
                             "data (" +
                             std::to_string(drive->rejects.size() - rejects_before) +
                             " lines rejected, the first: " + r.reason + ")");
      }
      if (f != Format::kDriveLog || drive->lines.empty())
        return Status::Error(file + ": no VN-100 or GPS data found");
    }
    *used = *used || builder->accepted() > before;
  }
  return Status::Ok();
}

}  // namespace

Status ReadInputUnits(const std::vector<InputUnit>& units, const std::vector<ReadOptions>& options,
                      Drive* drive) {
  DriveBuilder builder(drive);
  for (size_t i = 0; i < units.size(); ++i) {
    bool used = false;
    Status st = ReadInputUnit(units[i], options[i], &builder, drive, &used);
    if (!st.ok()) return st;
  }
  builder.Finish();
  return Status::Ok();
}

Status ReadInputUnit(const InputUnit& unit, const ReadOptions& options, PendingRead* read) {
  bool used = false;
  return ReadInputUnit(unit, options, read->builder(), read->drive(), &used);
}

Status ReadRecordings(const std::vector<std::string>& paths, const ReadOptions& options,
                      Drive* drive) {
  std::vector<InputUnit> units;
  Status st = CollectInputs(paths, &units);
  if (!st.ok()) return st;
  DriveBuilder builder(drive);
  std::map<std::string, bool> folder_used;  // per folder argument: some file in it was read
  for (const auto& unit : units) {
    bool used = false;
    st = ReadInputUnit(unit, options, &builder, drive, &used);
    if (!st.ok()) return st;
    if (unit.from_folder) folder_used[unit.argument] = folder_used[unit.argument] || used;
  }
  for (const auto& [folder, used] : folder_used) {
    if (!used) {
      return Status::Error(folder + ": folder holds no recording navfuse can read" +
                           (drive->notes.empty() ? "" : " (" + drive->notes.front() + ")"));
    }
  }
  builder.Finish();
  return Status::Ok();
}

}  // namespace navfuse
