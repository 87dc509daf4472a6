#include "drivers/msg_files.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

namespace navfuse {
namespace {

namespace fs = std::filesystem;

// Levels searched below a --msg-path folder: enough for DIR/src/<group>/<pkg>/msg and for an
// install tree's DIR/<pkg>/share/<pkg>/msg.
constexpr int kMsgPathDepth = 5;
// Below a workspace's src/: <pkg>/msg and <group>/<pkg>/msg.
constexpr int kWorkspaceDepth = 3;
// Folder entries looked at per searched folder, so that a --msg-path of a home folder or a
// huge workspace costs a bounded time.
constexpr size_t kMaxEntriesPerRoot = 50000;

bool IsPrimitive(std::string_view t) {
  static const std::set<std::string_view> kPrimitives = {
      "bool",   "byte",   "char",    "int8",   "uint8",   "int16",   "uint16",
      "int32",  "uint32", "int64",   "uint64", "float32", "float64", "float",
      "double", "string", "wstring", "time",   "duration"};
  return kPrimitives.count(t) > 0;
}

// The full name of a field's type as written inside `package`.
std::string DependencyName(const std::string& type, std::string_view package) {
  if (type.find('/') != std::string::npos) return type;  // already "pkg/Type"
  if (type == "Header") return "std_msgs/Header";
  return std::string(package) + "/" + type;
}

// "pkg/msg/Name" -> "pkg/Name".
std::string WithoutMsg(std::string_view type) {
  std::string t(type);
  size_t pos = t.find("/msg/");
  if (pos != std::string::npos) t.erase(pos, 4);
  return t;
}

struct Scan {
  size_t budget = kMaxEntriesPerRoot;
  std::set<std::string> seen_files;
};

// The .msg files in dir (and depth levels below it), sorted by path within each folder.
void ScanFolder(const fs::path& dir, int depth, Scan* scan, std::vector<MsgFileEntry>* out) {
  std::error_code ec;
  fs::directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec);
  std::vector<fs::path> files, subdirs;
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    if (scan->budget == 0) return;
    --scan->budget;
    const fs::path p = it->path();
    const std::string name = p.filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code e;
    if (it->is_directory(e)) {
      if (depth > 0) subdirs.push_back(p);
    } else if (p.extension() == ".msg") {
      files.push_back(p);
    }
  }
  std::sort(files.begin(), files.end());
  std::sort(subdirs.begin(), subdirs.end());
  const bool in_msg_folder = dir.filename() == "msg";
  for (const fs::path& f : files) {
    if (!scan->seen_files.insert(f.lexically_normal().string()).second) continue;
    MsgFileEntry entry;
    entry.package = in_msg_folder ? dir.parent_path().filename().string() : std::string();
    entry.name = f.stem().string();
    entry.path = f.string();
    out->push_back(std::move(entry));
  }
  for (const fs::path& d : subdirs) ScanFolder(d, depth - 1, scan, out);
}

bool IsFolder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

}  // namespace

MsgFiles::MsgFiles(std::string bag_path, std::vector<std::string> msg_paths)
    : bag_path_(std::move(bag_path)), msg_paths_(std::move(msg_paths)) {}

void MsgFiles::Index() const {
  if (indexed_) return;
  indexed_ = true;
  Scan scan;
  for (const std::string& dir : msg_paths_) {
    searched_.push_back("--msg-path " + dir);
    scan.budget = kMaxEntriesPerRoot;
    ScanFolder(fs::path(dir), kMsgPathDepth, &scan, &entries_);
  }
  std::error_code ec;
  fs::path bag = fs::absolute(fs::path(bag_path_), ec).lexically_normal();
  const fs::path bag_dir = IsFolder(bag) ? bag : bag.parent_path();
  for (const fs::path& beside : {bag_dir, bag_dir.parent_path()}) {
    searched_.push_back(beside.string());
    scan.budget = kMaxEntriesPerRoot;
    ScanFolder(beside, 0, &scan, &entries_);
    ScanFolder(beside / "msg", 0, &scan, &entries_);
  }
  bool workspace = false;
  for (fs::path a = bag_dir; !a.empty(); a = a.parent_path()) {
    if (IsFolder(a / "src")) {
      workspace = true;
      searched_.push_back((a / "src").string());
      scan.budget = kMaxEntriesPerRoot;
      ScanFolder(a / "src", kWorkspaceDepth, &scan, &entries_);
    }
    if (a == a.parent_path()) break;
  }
  if (!workspace) searched_.push_back("no workspace src/ above the bag");
}

const MsgFiles::Entry* MsgFiles::Lookup(std::string_view package, std::string_view name,
                                        bool any_package) const {
  for (const Entry& e : entries_)
    if (e.package == package && e.name == name) return &e;
  // A loose Imu.msg is somebody's own type, not sensor_msgs/Imu.
  static const std::set<std::string_view> kStandard = {"std_msgs", "sensor_msgs", "geometry_msgs",
                                                       "builtin_interfaces"};
  if (kStandard.count(package)) return nullptr;
  for (const Entry& e : entries_)
    if (e.package.empty() && e.name == name) return &e;
  if (!any_package) return nullptr;
  // A package folder named unlike the package the bag names: a unique file name will do.
  const Entry* only = nullptr;
  for (const Entry& e : entries_) {
    if (e.name != name) continue;
    if (only != nullptr) return nullptr;
    only = &e;
  }
  return only;
}

Status MsgFiles::Load(std::string_view type, MsgRegistry* reg, std::string* file) const {
  file->clear();
  const std::string top = WithoutMsg(type);
  std::vector<std::string> todo{top};
  std::set<std::string> done;
  while (!todo.empty()) {
    const std::string full = todo.back();
    todo.pop_back();
    const size_t slash = full.find('/');
    if (!done.insert(full).second || slash == std::string::npos) continue;
    const std::string package = full.substr(0, slash);
    const MsgType* type_def = reg->Find(full);
    if (type_def == nullptr) {
      Index();  // only when something is missing: most bags describe their types
      const Entry* entry = Lookup(package, full.substr(slash + 1), full == top);
      if (entry == nullptr) continue;  // the built-in types may know it
      std::ifstream in(entry->path, std::ios::binary);
      if (!in.is_open())
        return Status::Error(entry->path + ": cannot read this message definition");
      std::stringstream text;
      text << in.rdbuf();
      Status st = reg->AddDefinition(full, text.str(), entry->path);
      if (!st.ok()) return Status::Error(st.message() + "; fix or remove the file");
      if (full == top) *file = entry->path;
      type_def = reg->Find(full);
      if (type_def == nullptr) continue;
    }
    // A type already defined (by the bag) may still lack some of the types it uses.
    for (const MsgField& f : type_def->fields)
      if (!IsPrimitive(f.type)) todo.push_back(DependencyName(f.type, package));
  }
  return Status::Ok();
}

std::string MsgFiles::Searched() const {
  Index();
  std::string out;
  for (const std::string& s : searched_) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace navfuse
