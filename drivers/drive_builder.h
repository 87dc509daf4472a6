// DriveBuilder: the one place where readers put what they found. Raw sentences are parsed here
// (so every reader judges lines the same way); numbers-only records are re-encoded into
// sentences for the drive log; Finish() orders the streams, merges RMC/VTG into GGA fixes by
// fix time, drops repeated GPS rows and settles the magnetometer units.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/drive.h"

namespace navfuse {

class VnymrMemo;

struct SourceRef {
  std::string file;  // path, plus " topic" for bags
  int64_t line = 0;  // 1-based line/row/message number; 0 if none
};

// Units of a numeric magnetometer field. kAuto: decided per file from the field magnitude
// (the Earth's field plus a car's hard iron is 0.1-2 G: tesla values are ~1e-5, uT ~10-100).
enum class MagUnit { kAuto, kGauss, kTesla, kMicrotesla, kMilligauss };

class DriveBuilder {
 public:
  explicit DriveBuilder(Drive* drive);
  // A copy of other's unfinished state, filling drive (which holds a copy of other's drive).
  DriveBuilder(const DriveBuilder& other, Drive* drive);
  DriveBuilder(const DriveBuilder&) = delete;
  DriveBuilder& operator=(const DriveBuilder&) = delete;

  // Adds what later holds (unfinished, filling later_drive) after what this one holds: Finish
  // then gives the drive that adding later's input here would have given. False, with nothing
  // changed, when both read the same file (their receive-time order checks would have been one).
  bool Append(DriveBuilder&& later, Drive&& later_drive);

  // A raw sentence as received at t_ns. The stream is taken from the sentence type.
  void AddSentence(int64_t t_ns, std::string_view text, const SourceRef& where);
  // A line of a drive log: stream given, text kept byte for byte even if rejected.
  void AddLogLine(int64_t t_ns, Stream stream, std::string_view text, const SourceRef& where);

  // Numbers only (no sentence kept by the recording): re-encoded as $VNYMR / $GPGGA (+$GPRMC
  // when speed or course is known). s.t_s and fix.t_s are ignored; t_ns is used.
  void AddImu(int64_t t_ns, const ImuSample& s, MagUnit unit, const SourceRef& where);
  void AddGps(int64_t t_ns, const GpsFix& fix, const SourceRef& where);
  // A magnetometer-only record (sensor_msgs/MagneticField on its own topic): joined in Finish to
  // numeric IMU records that lack a magnetometer, by nearest time (within 0.1 s).
  void AddMag(int64_t t_ns, const Eigen::Vector3d& mag, MagUnit unit, const SourceRef& where);

  void Reject(const SourceRef& where, std::string reason, std::string_view text = {});
  void Note(std::string note);
  void AddSource(std::string path);
  // Rejects recorded only as comments of a drive log ("# rejected ..."), restored on import.
  void RestoreReject(RejectedLine r);

  // Drive log header and comment lines, kept so an import writes them back.
  void AddOrigin(std::string line);
  void SetReencoded() { drive_->reencoded = true; }
  void AddLogComment(std::string text);

  // Records added so far that will become samples (for "this file gave nothing" checks).
  size_t accepted() const {
    return imu_.size() + numeric_imu_.size() + nmea_.size() + mag_only_.size();
  }

  // Room for this many more lines and IMU samples, of which numeric_imu come as numbers
  // (AddImu). A reader's estimate; only a hint.
  void Reserve(size_t records, size_t numeric_imu = 0);

  // Call once after all input has been added.
  void Finish();

 private:
  struct PendingImu {
    int64_t t_ns;
    ImuSample s;
    MagUnit unit;
    uint32_t file;  // index into pending_files_: a path per record would be an allocation each
    int64_t line;
  };
  struct PendingNmea {  // a GGA/RMC/VTG waiting for the merge by fix time
    int64_t t_ns;
    size_t order;
    int kind;  // 0 GGA, 1 RMC, 2 VTG, 3 numeric fix
    GpsFix fix;
    bool valid;
  };
  void AddParsed(int64_t t_ns, std::string_view text, const SourceRef& where, bool keep_line,
                 std::optional<Stream> stream);
  // A parsed IMU sample received at t_ns (its t_s is set from it), in receive-time order checks.
  void AddImuSample(int64_t t_ns, const ImuSample& sample, const SourceRef& where);
  uint32_t PendingFile(const std::string& file);
  void JoinMagOnly();
  // Receive times that go back or repeat within one file and stream, noted with file and line.
  void CheckOrder(int64_t t_ns, Stream stream, const SourceRef& where);
  void NoteOrder();
  void ReencodeNumericImu();
  // imu_ in receive-time order (stable), counting the samples that went back in time.
  void SortImuByReceiveTime();
  void FinishImu();
  void FinishGps();

  Drive* drive_;
  std::vector<ImuSample> imu_;     // parsed sentences
  std::vector<int64_t> imu_t_ns_;  // their receive times, which order them
  std::vector<PendingImu> numeric_imu_;
  std::vector<PendingImu> mag_only_;
  std::vector<std::string> pending_files_;  // the files of numeric_imu_ and mag_only_
  // Encodings of numeric_imu_ shared with this read's copies: one per read appended here.
  std::vector<std::shared_ptr<VnymrMemo>> memos_;
  std::vector<PendingNmea> nmea_;
  size_t order_ = 0;
  bool lines_from_log_only_ = true;
  struct OrderState {
    int64_t last_t_ns = 0;
    int64_t last_line = 0;
    size_t backwards = 0, repeats = 0;
    std::string first_backwards, first_repeat;  // "file:line: ..." of the first of each
  };
  std::map<std::pair<std::string, int>, OrderState> time_order_;  // by (file, stream)
  // The entry CheckOrder used last, with its key: consecutive lines mostly share it.
  const std::pair<std::string, int>* last_order_key_ = nullptr;
  OrderState* last_order_ = nullptr;
};

}  // namespace navfuse
