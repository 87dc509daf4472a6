// Reading any recording our users have, chosen by content: navfuse drive logs, raw NMEA /
// VN-100 text logs, CSV exported from bags, ROS 1 bags, ROS 2 bags (sqlite3 .db3 and MCAP),
// MATLAB v5 .mat. A folder is read as a ROS 2 bag when it holds metadata.yaml, otherwise as the
// recordings it contains.
#pragma once

#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/field_picker.h"
#include "drivers/status.h"

namespace navfuse {

class PendingRead;

struct ReadOptions {
  ColumnMap columns;               // hand-given CSV column roles (--columns), empty: detect
  double text_imu_rate_hz = 40.0;  // for VN-100 text without timestamps: assumed output rate
  std::string date;                // "YYYY-MM-DD" for NMEA text with no date and no timestamps
  // Folders of .msg files (--msg-path) for bag message types the bag does not describe; the
  // bag's folder, its parent and a colcon workspace above it are searched as well.
  std::vector<std::string> msg_paths;
};

enum class Format {
  kUnknown,
  kDriveLog,
  kTextLog,
  kCsv,
  kRos1Bag,
  kRos2Sqlite,
  kMcap,
  kMat,
};
const char* FormatName(Format f);

// Looks at the file's first bytes (and the name only to break ties).
Format DetectFormat(const std::string& path);

// One thing read on its own: a file, or a ROS 2 bag folder (its data files).
struct InputUnit {
  std::string path;                // the file or bag folder
  std::vector<std::string> files;  // what is read: path itself, or the bag's data files
  bool from_folder = false;        // found in a folder given: unreadable files are noted, skipped
  std::string skip_note;           // non-empty: a bag folder found broken, said instead of read
  std::string argument;            // the path given that led here
};

// Expands the paths given (files, ROS 2 bag folders, folders searched to depth 4) into units,
// sorted by path within each folder. A missing path or an empty folder is an error.
Status CollectInputs(const std::vector<std::string>& paths, std::vector<InputUnit>* units);

// Reads the units (options[i] for units[i]) into one Drive, then finishes it.
Status ReadInputUnits(const std::vector<InputUnit>& units, const std::vector<ReadOptions>& options,
                      Drive* drive);

// Reads one unit into read, unfinished (see PendingRead), with the checks ReadInputUnits makes.
Status ReadInputUnit(const InputUnit& unit, const ReadOptions& options, PendingRead* read);

// Reads every path (files or folders) into one Drive, then finishes it. Rejected lines are
// recorded in the drive; an unusable input returns an error naming the file.
Status ReadRecordings(const std::vector<std::string>& paths, const ReadOptions& options,
                      Drive* drive);

}  // namespace navfuse
