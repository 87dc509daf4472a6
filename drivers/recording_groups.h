// Grouping what a folder (or a list of files) holds into recordings. Each file or ROS 2 bag is
// read on its own first; then the same data held twice (a bag and its CSV export) is kept once,
// a GPS text file with times of day only is placed on a date or kept apart, and the rest is
// joined into recordings by time: files whose spans overlap or touch are one recording.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/recording.h"
#include "drivers/status.h"

namespace navfuse {

class PendingRead;

struct GroupingOptions {
  // Files whose spans are closer than this are one recording (s): an IMU log and a GPS log
  // started by hand a moment apart still touch.
  double touch_gap_s = 2.0;
  // Two copies of one stream agree in their sampled times to within this (s): a CSV export
  // rounds the bag's stamps to about 1e-5 s; a fifth of a 40 Hz interval keeps neighbours apart.
  double duplicate_time_tolerance_s = 0.005;
  // ... and in their sample counts to within this fraction (an export may drop a last row).
  double duplicate_count_tolerance = 0.01;
};

struct StreamSpan {
  size_t count = 0;
  double first_s = kNaN, last_s = kNaN;  // receive times, Unix seconds
};

// One unit (file or bag), read alone.
struct RecordingPart {
  InputUnit unit;
  Format format = Format::kUnknown;
  StreamSpan imu, gps;
  bool dateless = false;    // NMEA times of day only, placed in 1970 when read
  std::string placed_date;  // YYYY-MM-DD it is read on, where it was placed
  Drive drive;              // what it gave alone, kept for reading it alone
  // The unit's read before Finish, kept while the part may be joined to others, so that a
  // recording of several parts is built from them without reading its files again.
  std::shared_ptr<PendingRead> pending;
  double first_s() const;
  double last_s() const;
};

struct Recording {
  std::vector<RecordingPart> parts;
  StreamSpan imu, gps;
  double first_s() const;
  double last_s() const;
  std::vector<std::string> paths() const;  // the units' paths, in order
};

struct RecordingGroups {
  std::vector<Recording> recordings;  // by start time
  std::vector<std::string> notes;     // copies dropped, dateless files placed or set apart, skips
  bool from_folder = false;           // a folder was searched (info lists what it found)
};

// Reads each unit of paths alone and groups them. An input the user named that cannot be read is
// an error, as in ReadRecordings; a folder with nothing readable is one too.
Status GroupRecordings(const std::vector<std::string>& paths, const ReadOptions& options,
                       const GroupingOptions& grouping, RecordingGroups* groups);

// Reads recording `index` into drive (the part's own drive when it is one file, else its parts'
// reads joined), with the grouping's notes added when with_notes. options are those given to
// GroupRecordings. Moves what it uses out of groups: a second call reads the files again.
Status ReadGroupedRecording(RecordingGroups* groups, size_t index, const ReadOptions& options,
                            Drive* drive, bool with_notes = true);

// The recordings as JSON: per recording its files, sample counts, start (Unix s and UTC text)
// and duration, and whether its times are times of day only.
nlohmann::json RecordingsJson(const RecordingGroups& groups);

// One line per recording: "1. FILES: imu N, gps N; START UTC, DURATION s".
std::vector<std::string> RecordingLines(const RecordingGroups& groups);

// Ok for one recording; else an error whose first line says "WHAT holds N recordings; give one:"
// and then, per recording, its line and the command line argv with the inputs replaced by its
// files. inputs are the paths as given.
Status RequireOneRecording(const RecordingGroups& groups, const std::vector<std::string>& inputs,
                           const std::vector<std::string>& argv);

}  // namespace navfuse
