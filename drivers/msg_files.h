// .msg definition files on disk, for the message types a bag does not describe (a ROS 2 .db3
// stores no definitions; an MCAP schema or a ROS 1 connection may lack one).
//
// Where they are looked for, in this order: each --msg-path folder (searched down to a few
// levels), the bag's folder and its parent, and the src/ tree of every colcon workspace above
// the bag (ws/src/<pkg>/msg/X.msg, the bag anywhere under ws/), nearest first. A file
// <pkg>/msg/Name.msg defines <pkg>/Name; a Name.msg in a folder not named msg defines Name for
// whichever package asks for it (never a standard one: std_msgs, sensor_msgs, ...).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "drivers/ros_message.h"
#include "drivers/status.h"

namespace navfuse {

// One .msg file found.
struct MsgFileEntry {
  std::string package;  // the folder above msg/; empty: any package
  std::string name;     // "IMUmsg"
  std::string path;
};

class MsgFiles {
 public:
  // bag_path: the bag file read; msg_paths: the --msg-path folders. The folders are listed on
  // first use.
  MsgFiles(std::string bag_path, std::vector<std::string> msg_paths);

  // Adds to reg, from files, the definition of `type` ("pkg/Name" or "pkg/msg/Name") and of every
  // type its fields use, each only where reg holds none yet. *file: the file that defined `type`,
  // empty when no file does (not an error). A file that does not parse is an error naming it and
  // its line.
  Status Load(std::string_view type, MsgRegistry* reg, std::string* file) const;

  // The folders looked in, for notes: "--msg-path DIR, BAGDIR, PARENT, WS/src".
  std::string Searched() const;

 private:
  using Entry = MsgFileEntry;
  void Index() const;
  // The file for package/name: in that package's msg/ folder, else a loose Name.msg (not for the
  // standard packages), else (any_package: for a topic's own type) the one Name.msg of another
  // package.
  const Entry* Lookup(std::string_view package, std::string_view name, bool any_package) const;

  std::string bag_path_;
  std::vector<std::string> msg_paths_;
  mutable bool indexed_ = false;
  mutable std::vector<Entry> entries_;
  mutable std::vector<std::string> searched_;
};

}  // namespace navfuse
