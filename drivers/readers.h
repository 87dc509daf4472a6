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
// hemisphere letters) is marked by a drive note starting with this text. The readers leave the
// longitudes as the file has them; a job checks the track against the gyro's turns
// (estimator/screening/handedness.h) and mends a mirrored one.
inline constexpr std::string_view kLongitudeSignUnverified = "longitude sign unverified";

}  // namespace navfuse
