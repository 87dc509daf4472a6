// ROS message definitions and their decoding into flat named fields for FieldPicker.
//
// Definitions are the .msg text that ROS 1 bags store in each
// connection header
// ("message_definition": the top type's fields, then "====...\nMSG: pkg/Type\n..." sections for
// every dependency) and that MCAP stores as "ros2msg" schemas (same layout). ROS 2 .db3 bags
// store no definitions: MsgRegistry::AddKnownTypes() supplies sensor_msgs, std_msgs,
// geometry_msgs, builtin_interfaces and the custom VN-100/GPS types seen in the datasets.
//
// Flattened names: nested fields joined with '.', array elements as "name[i]"
// (e.g. "header.stamp.sec", "orientation_covariance[4]", "raw"). Text fields (string, char
// arrays) have is_text set.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/field_picker.h"
#include "drivers/status.h"

namespace navfuse {

enum class RosDialect { kRos1, kRos2 };

struct MsgField {
  std::string type;  // as written, without array suffix: "float64", "Header", "pkg/Type"
  std::string name;
  enum class Array { kNone, kFixed, kDynamic };
  Array array = Array::kNone;
  size_t fixed_size = 0;  // for kFixed
  // ROS 2 bounded string / sequence ("string<=8", "float64[<=3]") are decoded as dynamic.
};

struct MsgType {
  std::string full_name;         // "pkg/Type" (ROS 2 "pkg/msg/Type" normalised to "pkg/Type")
  std::vector<MsgField> fields;  // constants left out
};

class MsgRegistry {
 public:
  explicit MsgRegistry(RosDialect dialect) : dialect_(dialect) {}
  RosDialect dialect() const { return dialect_; }

  // Parses a full definition text (top type + dependency sections) for top_type. Errors name
  // source (a .msg file's path) with the line, or "definition of top_type" when source is empty.
  Status AddDefinition(std::string_view top_type, std::string_view text,
                       std::string_view source = {});
  // Adds built-in knowledge of standard and dataset types not already defined.
  void AddKnownTypes();

  // Resolves a type name as written inside `context_package` ("Header" -> "std_msgs/Header",
  // "Vector3" in package geometry_msgs -> "geometry_msgs/Vector3"); nullptr if unknown.
  const MsgType* Find(std::string_view name, std::string_view context_package = {}) const;

 private:
  RosDialect dialect_;
  std::vector<MsgType> types_;
};

// Definition texts (.msg syntax, dependency sections as in AddDefinition) of the standard types
// and of the custom VN-100/GPS types seen in the datasets, keyed by full type name; used by
// MsgRegistry::AddKnownTypes(). Lives in ros_known_types.cc.
struct KnownRosType {
  std::string full_name;  // "sensor_msgs/Imu"
  std::string definition;
};
std::vector<KnownRosType> KnownRosTypes(RosDialect dialect);

struct FlatMessage {
  std::vector<std::string> names;
  std::vector<FieldValue> values;
};

// ROS 1 serialization (little endian, no alignment, uint32 length before strings and dynamic
// arrays, time/duration as two int32/uint32).
Status DecodeRos1(const MsgRegistry& reg, const MsgType& type, const uint8_t* data, size_t size,
                  FlatMessage* out);
// CDR (XCDR1) as ROS 2 uses it: 4-byte encapsulation header (endianness from it), alignment of
// each primitive to its size relative to the end of the header, strings with uint32 length
// including the terminating NUL, sequences with uint32 count.
Status DecodeCdr(const MsgRegistry& reg, const MsgType& type, const uint8_t* data, size_t size,
                 FlatMessage* out);

}  // namespace navfuse
