// The per-format readers behind ReadRecordings(). Each adds what it finds to a DriveBuilder and
// returns an error only when the file as a whole is unusable (naming the file).
#pragma once

#include <string>
#include <string_view>

#include "drivers/drive_builder.h"
#include "drivers/recording.h"
#include "drivers/status.h"

namespace navfuse {

Status ReadDriveLog(const std::string& path, DriveBuilder* out);
Status ReadTextLog(const std::string& path, const ReadOptions& options, DriveBuilder* out);
Status ReadCsv(const std::string& path, const ReadOptions& options, DriveBuilder* out);
Status ReadRos1Bag(const std::string& path, const ReadOptions& options, DriveBuilder* out);
// A .db3 file; metadata.yaml beside it (if any) gives the topic types.
Status ReadRos2Sqlite(const std::string& path, const ReadOptions& options, DriveBuilder* out);
Status ReadMcap(const std::string& path, const ReadOptions& options, DriveBuilder* out);
Status ReadMat(const std::string& path, const ReadOptions& options, DriveBuilder* out);

// GPS read from a layout that may have lost the longitude's sign (a bare .mat matrix has no
// hemisphere letters) is marked by a drive note starting with this text.
inline constexpr std::string_view kLongitudeSignUnverified = "longitude sign unverified";

// Whether the GPS track turns the same way as gyro z: the correlation of the GPS course rate
// (from successive fixes while moving > 3 m/s) with the mean gyro z over the same interval.
struct HandednessResult {
  double correlation = kNaN;
  size_t pairs = 0;       // course-rate samples compared
  bool decided = false;   // |correlation| large enough for a verdict
  bool mirrored = false;  // strongly negative: the track is the mirror image of the drive
};
HandednessResult GpsHandedness(const Drive& drive);

// Call on a finished drive (DriveBuilder::Finish). Does nothing unless a reader left the
// kLongitudeSignUnverified note; then flips positive longitudes to west (in gps and in the
// re-encoded GGA/RMC lines) when GpsHandedness says mirrored, and notes the verdict either way.
void CheckGpsHandedness(Drive* drive);

}  // namespace navfuse
