// FieldPicker: finds the VN-100 and GPS content in a record whose fields have names — a row of a
// CSV exported from a bag (bagpy "IMU.angular_velocity.x", rostopic -p "field.header.stamp",
// flat "gyro_x"), a decoded ROS message flattened to "header.stamp.sec", "raw", ..., or a struct
// of arrays in a .mat file. Built once per set of names (a CSV's column names, a bag
// connection) and then applied to each record.
//
// What it looks for, in this order:
//   1. a text field holding a $VNYMR or NMEA sentence: the sentence is used as received;
//   2. numeric VN-100 fields (gyro, accel, mag, and yaw/pitch/roll or an orientation quaternion)
//      or sensor_msgs/Imu / MagneticField layouts;
//   3. numeric GPS fields (latitude, longitude, altitude, HDOP, fix quality, ...) or NavSatFix.
// The receive time is the header stamp where it looks like Unix time, otherwise a record-time
// column ("Time", "%time", "stamp", "timestamps"), otherwise the caller's fallback (bag time).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/drive_builder.h"

namespace navfuse {

struct FieldValue {
  double number = kNaN;
  std::string text;
  bool is_text = false;
};

// Column roles a user can assign by hand for a dialect we have not seen (`--columns`):
// t (s), t_sec + t_nsec, t_ns, yaw pitch roll (deg), mag_x mag_y mag_z, accel_x accel_y accel_z,
// gyro_x gyro_y gyro_z, qx qy qz qw, lat lon alt hdop fix sats speed course, sentence.
struct ColumnMap {
  std::map<std::string, std::string> role_to_column;
  MagUnit mag_unit = MagUnit::kAuto;
  bool empty() const { return role_to_column.empty(); }
};

// Parses "gyro_x=wz,t=time,..." into a ColumnMap; error text on a bad role or syntax.
std::string ParseColumnMap(std::string_view spec, ColumnMap* out);

class FieldPicker {
 public:
  enum class Kind { kNothing, kSentence, kImuNumbers, kGpsNumbers, kMagNumbers };

  // names: the field names in record order. context: topic and/or type name, used as a hint
  // ("/imu", "sensor_msgs/MagneticField"). user: hand-given column roles, or nullptr.
  FieldPicker(const std::vector<std::string>& names, std::string_view context,
              const ColumnMap* user = nullptr);

  Kind kind() const { return kind_; }
  // What the numeric fields hold (used for records without a sentence).
  Kind numeric_kind() const { return numeric_kind_; }
  // e.g. "raw sentence in column 'raw'", "VN-100 numbers (gyro_x...)"; for messages and info.
  std::string Describe() const;

  // Whether Add reads field i's value for a role; the other fields count only as text holding a
  // sentence (one with a '$').
  bool ReadsField(size_t i) const {
    return std::find(at_.begin(), at_.end(), static_cast<int>(i)) != at_.end();
  }

  // values[i] belongs to names[i]. Adds one sample (or reject) to out.
  void Add(const std::vector<FieldValue>& values, int64_t fallback_t_ns, const SourceRef& where,
           DriveBuilder* out) const;

 private:
  // The roles Add reads, named in kRoleNames (field_picker.cc) in this order; their field
  // indices are looked up once, in the constructor, not per record.
  enum Role : int {
    kRecSec,
    kRecNsec,
    kTSec,
    kHdrSec,
    kHdrNsec,
    kHdrNs,
    kRecTime,
    kSentence,
    kGyroX,
    kGyroY,
    kGyroZ,
    kAccelX,
    kAccelY,
    kAccelZ,
    kMagX,
    kMagY,
    kMagZ,
    kYaw,
    kPitch,
    kRoll,
    kQx,
    kQy,
    kQz,
    kQw,
    kLat,
    kLon,
    kAlt,
    kHdop,
    kFix,
    kNavsatStatus,
    kSats,
    kSpeed,
    kCourse,
    kUtcTod,
    kRoleCount
  };
  int Find(std::string_view role) const;
  int At(Role role) const { return at_[role]; }
  // The field of role as a number (text read as one), NaN where the record has none.
  double Number(const std::vector<FieldValue>& values, Role role) const;
  // The record's receive time, ns: a Unix-time header stamp, else a record-time column, else
  // fallback_t_ns.
  int64_t ReceiveTimeNs(const std::vector<FieldValue>& values, int64_t fallback_t_ns) const;
  // The record's raw sentence: the sentence column's, else any text field's; nullptr for none.
  const std::string* Sentence(const std::vector<FieldValue>& values) const;
  // The numbers of an IMU / GPS record into out (or a rejection naming what is missing).
  void AddImuNumbers(const std::vector<FieldValue>& values, int64_t t_ns, const SourceRef& where,
                     DriveBuilder* out) const;
  void AddGpsNumbers(const std::vector<FieldValue>& values, int64_t t_ns, const SourceRef& where,
                     DriveBuilder* out) const;
  Kind kind_ = Kind::kNothing;
  Kind numeric_kind_ = Kind::kNothing;  // what the numbers hold, used when no sentence is found
  std::vector<std::string> names_;
  std::map<std::string, int, std::less<>> role_index_;  // role -> field index
  std::array<int, kRoleCount> at_{};                    // Role -> field index, -1: absent
  MagUnit mag_unit_ = MagUnit::kAuto;
  std::string description_;
};

}  // namespace navfuse
