// Message definitions navfuse knows without being told: the standard types the VN-100 and GPS
// drivers build on, and the custom types of the recordings in ../shared/datasets whose bags
// store no definitions (ROS 2 .db3). Each entry's text is complete: its own fields, then a
// "MSG: pkg/Type" section for every type it depends on, as a bag or MCAP schema would hold it.
//
// Custom layouts, confirmed against the bytes of the recordings:
//   nu-f24-shrirag10 (db3; topics table says imu_interfaces/msg/IMUmsg and
//   gps_interfaces/msg/GPSmsg, metadata.yaml says imu_msgs/msg/IMUmsg and gps_msgs/msg/GPSmsg):
//     IMUmsg: std_msgs/Header header, sensor_msgs/Imu imu, sensor_msgs/MagneticField mag_field,
//             string raw ($VNYMR sentence)                               -> 596 bytes per message
//     GPSmsg: std_msgs/Header header, float64 latitude, longitude, altitude, utm_easting,
//             utm_northing, int32 zone, string letter                    -> 80 bytes per message
//   nu-f25-rhoque-circles (MCAP, which stores these same definitions as its schemas):
//     custom_interfaces/Vectornav: header, sensor_msgs/Imu imu, sensor_msgs/MagneticField
//             mag_field, string raw
//     custom_msg/Customgps: header, float64 latitude, longitude, altitude, utm_easting,
//             utm_northing, uint8 zone, string letter, float64 hdop, string gpgga_read
#include <map>
#include <set>
#include <string>
#include <vector>

#include "drivers/ros_message.h"

namespace navfuse {
namespace {

struct Def {
  const char* name;
  const char* fields;             // .msg text of this type alone
  std::vector<const char*> deps;  // types its fields use, directly
};

const char* const kSeparator =
    "================================================================================\n";

std::vector<Def> Ros2Defs() {
  return {
      {"builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n", {}},
      {"builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n", {}},
      {"std_msgs/Header",
       "builtin_interfaces/Time stamp\nstring frame_id\n",
       {"builtin_interfaces/Time"}},
      {"geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n", {}},
      {"geometry_msgs/Quaternion", "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n", {}},
      {"sensor_msgs/Imu",
       "std_msgs/Header header\n"
       "geometry_msgs/Quaternion orientation\n"
       "float64[9] orientation_covariance\n"
       "geometry_msgs/Vector3 angular_velocity\n"
       "float64[9] angular_velocity_covariance\n"
       "geometry_msgs/Vector3 linear_acceleration\n"
       "float64[9] linear_acceleration_covariance\n",
       {"std_msgs/Header", "geometry_msgs/Quaternion", "geometry_msgs/Vector3"}},
      {"sensor_msgs/MagneticField",
       "std_msgs/Header header\n"
       "geometry_msgs/Vector3 magnetic_field\n"
       "float64[9] magnetic_field_covariance\n",
       {"std_msgs/Header", "geometry_msgs/Vector3"}},
      {"sensor_msgs/NavSatStatus",
       "int8 STATUS_NO_FIX=-1\n"
       "int8 STATUS_FIX=0\n"
       "int8 STATUS_SBAS_FIX=1\n"
       "int8 STATUS_GBAS_FIX=2\n"
       "int8 status\n"
       "uint16 SERVICE_GPS=1\n"
       "uint16 SERVICE_GLONASS=2\n"
       "uint16 SERVICE_COMPASS=4\n"
       "uint16 SERVICE_GALILEO=8\n"
       "uint16 service\n",
       {}},
      {"sensor_msgs/NavSatFix",
       "std_msgs/Header header\n"
       "sensor_msgs/NavSatStatus status\n"
       "float64 latitude\n"
       "float64 longitude\n"
       "float64 altitude\n"
       "float64[9] position_covariance\n"
       "uint8 COVARIANCE_TYPE_UNKNOWN=0\n"
       "uint8 COVARIANCE_TYPE_APPROXIMATED=1\n"
       "uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN=2\n"
       "uint8 COVARIANCE_TYPE_KNOWN=3\n"
       "uint8 position_covariance_type\n",
       {"std_msgs/Header", "sensor_msgs/NavSatStatus"}},
      // nu-f24-shrirag10: the same layout under the package names of both the db3 and its
      // metadata.yaml.
      {"imu_msgs/IMUmsg",
       "std_msgs/Header header\nsensor_msgs/Imu imu\nsensor_msgs/MagneticField mag_field\n"
       "string raw\n",
       {"std_msgs/Header", "sensor_msgs/Imu", "sensor_msgs/MagneticField"}},
      {"imu_interfaces/IMUmsg",
       "std_msgs/Header header\nsensor_msgs/Imu imu\nsensor_msgs/MagneticField mag_field\n"
       "string raw\n",
       {"std_msgs/Header", "sensor_msgs/Imu", "sensor_msgs/MagneticField"}},
      {"gps_msgs/GPSmsg",
       "std_msgs/Header header\nfloat64 latitude\nfloat64 longitude\nfloat64 altitude\n"
       "float64 utm_easting\nfloat64 utm_northing\nint32 zone\nstring letter\n",
       {"std_msgs/Header"}},
      {"gps_interfaces/GPSmsg",
       "std_msgs/Header header\nfloat64 latitude\nfloat64 longitude\nfloat64 altitude\n"
       "float64 utm_easting\nfloat64 utm_northing\nint32 zone\nstring letter\n",
       {"std_msgs/Header"}},
      // nu-f25-rhoque-circles.
      {"custom_interfaces/Vectornav",
       "std_msgs/Header header\nsensor_msgs/Imu imu\nsensor_msgs/MagneticField mag_field\n"
       "string raw\n",
       {"std_msgs/Header", "sensor_msgs/Imu", "sensor_msgs/MagneticField"}},
      {"custom_msg/Customgps",
       "std_msgs/Header header\nfloat64 latitude\nfloat64 longitude\nfloat64 altitude\n"
       "float64 utm_easting\nfloat64 utm_northing\nuint8 zone\nstring letter\nfloat64 hdop\n"
       "string gpgga_read\n",
       {"std_msgs/Header"}},
  };
}

// ROS 1 bags carry their own definitions; these cover a bag whose connection header lacks one.
std::vector<Def> Ros1Defs() {
  return {
      {"std_msgs/Header", "uint32 seq\ntime stamp\nstring frame_id\n", {}},
      {"geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n", {}},
      {"geometry_msgs/Quaternion", "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n", {}},
      {"sensor_msgs/Imu",
       "Header header\n"
       "geometry_msgs/Quaternion orientation\n"
       "float64[9] orientation_covariance\n"
       "geometry_msgs/Vector3 angular_velocity\n"
       "float64[9] angular_velocity_covariance\n"
       "geometry_msgs/Vector3 linear_acceleration\n"
       "float64[9] linear_acceleration_covariance\n",
       {"std_msgs/Header", "geometry_msgs/Quaternion", "geometry_msgs/Vector3"}},
      {"sensor_msgs/MagneticField",
       "Header header\n"
       "geometry_msgs/Vector3 magnetic_field\n"
       "float64[9] magnetic_field_covariance\n",
       {"std_msgs/Header", "geometry_msgs/Vector3"}},
      {"sensor_msgs/NavSatStatus",
       "int8 STATUS_NO_FIX=-1\n"
       "int8 STATUS_FIX=0\n"
       "int8 STATUS_SBAS_FIX=1\n"
       "int8 STATUS_GBAS_FIX=2\n"
       "int8 status\n"
       "uint16 SERVICE_GPS=1\n"
       "uint16 SERVICE_GLONASS=2\n"
       "uint16 SERVICE_COMPASS=4\n"
       "uint16 SERVICE_GALILEO=8\n"
       "uint16 service\n",
       {}},
      {"sensor_msgs/NavSatFix",
       "Header header\n"
       "sensor_msgs/NavSatStatus status\n"
       "float64 latitude\n"
       "float64 longitude\n"
       "float64 altitude\n"
       "float64[9] position_covariance\n"
       "uint8 COVARIANCE_TYPE_UNKNOWN=0\n"
       "uint8 COVARIANCE_TYPE_APPROXIMATED=1\n"
       "uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN=2\n"
       "uint8 COVARIANCE_TYPE_KNOWN=3\n"
       "uint8 position_covariance_type\n",
       {"std_msgs/Header", "sensor_msgs/NavSatStatus"}},
  };
}

// Appends the sections of every type `name` depends on (each once, depth first).
void AppendDeps(const std::map<std::string, const Def*>& by_name, const Def& def,
                std::set<std::string>* done, std::string* text) {
  for (const char* dep : def.deps) {
    if (!done->insert(dep).second) continue;
    auto it = by_name.find(dep);
    if (it == by_name.end()) continue;
    *text += kSeparator;
    *text += "MSG: ";
    *text += dep;
    *text += "\n";
    *text += it->second->fields;
    AppendDeps(by_name, *it->second, done, text);
  }
}

}  // namespace

std::vector<KnownRosType> KnownRosTypes(RosDialect dialect) {
  const std::vector<Def> defs = dialect == RosDialect::kRos2 ? Ros2Defs() : Ros1Defs();
  std::map<std::string, const Def*> by_name;
  for (const Def& d : defs) by_name[d.name] = &d;
  std::vector<KnownRosType> out;
  out.reserve(defs.size());
  for (const Def& d : defs) {
    std::string text = d.fields;
    std::set<std::string> done{d.name};
    AppendDeps(by_name, d, &done, &text);
    out.push_back({d.name, std::move(text)});
  }
  return out;
}

}  // namespace navfuse
