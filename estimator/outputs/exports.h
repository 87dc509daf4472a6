// Exports: the calibration in the forms other tools load, and trajectories as map files.
//
// navfuse's magnetometer model is corrected = S (m - b): b = Calibration::hard_iron_gauss, S =
// Calibration::soft_iron, body frame (x forward, y right, z down), gauss. Each tool writes it
// its own way; every writer below has a reader that parses the file back and applies the
// numbers in that tool's convention (Apply*), so tests can hold each file against S (m - b):
//
//   calibration.json / .yaml  navfuse's own keys (estimator/calibration.h) plus fit and source.
//   VN-100 register 23        X = C (M - B), C = S, B = b in gauss (VN-100 user manual UM001,
//                             "Magnetometer Compensation", register 23: C[0,0]..C[2,2] row by
//                             row, then B[0..2]); followed by $VNWNV to keep it over a reset.
//   ArduPilot .param          field = M (raw + OFS), raw and OFS in milligauss, OFS = -b
//                             (AP_Compass_Backend::correct_field: mag += offsets; mag = mat*mag
//                             with mat = [DIA_X ODI_X ODI_Y; ODI_X DIA_Y ODI_Z; ODI_Y ODI_Z
//                             DIA_Z]). M must be symmetric, so S = R P (polar decomposition):
//                             M = P / k with k = trace(P) / 3 (diagonal near 1), and
//                             S (m - b) = k R M (m - b): k and the leftover rotation R (the
//                             mounting misalignment) are reported, not applied.
//   PX4 (QGC .params)         corrected = Scale (raw - OFF), gauss (PX4 sensor_calibration/
//                             Magnetometer: Correct() = rot * (scale * (data - offset)), scale
//                             = [XSCALE XODIAG YODIAG; XODIAG YSCALE ZODIAG; YODIAG ZODIAG
//                             ZSCALE]); the same P / k and R as ArduPilot.
//   MATLAB                    magcal's C = (D - b) * A with row vectors, so A = S' and b = b'.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/status.h"
#include "estimator/common/calibration.h"
#include "estimator/common/text_output.h"  // WriteTextFile
#include "estimator/common/trajectory.h"

namespace navfuse {

// How good the fit is and which data made it; NaN / empty where unknown.
struct CalibrationProvenance {
  std::string method;               // "ellipse fit on circles", "smoother", ...
  std::vector<std::string> inputs;  // recordings the data came from
  double t_begin_s = std::numeric_limits<double>::quiet_NaN();  // span used, receive time, s
  double t_end_s = std::numeric_limits<double>::quiet_NaN();
  int samples = 0;                                                // magnetometer samples in the fit
  double field_gauss = std::numeric_limits<double>::quiet_NaN();  // |S (m - b)|
  double residual_rms_gauss = std::numeric_limits<double>::quiet_NaN();  // of the fit
  double heading_sweep_turns = std::numeric_limits<double>::quiet_NaN();
  std::string sigma_method;  // how the 1-sigma was obtained ("bootstrap", "covariance")
  std::vector<std::string> notes;
  // The calibration verdict (calibration_verdict.h VerdictToJson); null where none was made.
  nlohmann::json verdict;
  // Where b_z was assumed, not measured: "from an assumed dip of ...". Empty otherwise.
  std::string b_z_note;
};

// The comments every export carries: the verdict's summary ("poor: the fit residual ...") and,
// next to the z value, where b_z came from. Empty strings are left out.
struct ExportNotes {
  std::string verdict;
  std::string b_z;
};
ExportNotes ExportNotesOf(const CalibrationProvenance& p);
// The verdict comment as written: "calibration verdict: poor: ...".
std::string VerdictComment(const std::string& summary);
// The grade word of a verdict comment line ("# calibration verdict: poor: ..."), else empty.
std::string GradeOfVerdictComment(const std::string& line);

// S = R P with R a rotation and P symmetric positive definite, P = k Pn with trace(Pn) = 3.
struct SoftIronPolar {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();   // R
  Eigen::Matrix3d symmetric = Eigen::Matrix3d::Identity();  // Pn (diagonal near 1)
  double scale = 1.0;                                       // k
  // R = Rz(yaw) Ry(pitch) Rx(roll), degrees: the mounting misalignment the tools cannot hold.
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
};
// Error when S is singular or a reflection (det S <= 0): then no rotation + symmetric split exists.
Status DecomposeSoftIron(const Eigen::Matrix3d& soft_iron, SoftIronPolar* polar);
// R from roll/pitch/yaw in degrees, the convention above.
Eigen::Matrix3d RotationFromRpyDeg(double roll_deg, double pitch_deg, double yaw_deg);

// ---- calibration.json / calibration.yaml -------------------------------------------------

// {"format", "convention", "calibration": {...navfuse keys, "sigma"}, "fit", "source",
//  "soft_iron_polar"}, and "verdict" and "b_z_note" where the provenance has them. sigma may be
// null.
nlohmann::json CalibrationExportJson(const Calibration& c, const Calibration* sigma,
                                     const CalibrationProvenance& p);
// The same content as YAML (block mappings, arrays in flow style).
std::string JsonToYaml(const nlohmann::json& j);
// Reads YAML written by JsonToYaml (a subset: block mappings of scalars and flow values; a
// '#' after a space outside quotes starts a comment).
Status YamlToJson(const std::string& text, nlohmann::json* j);

// ---- VN-100 --------------------------------------------------------------------------------

// "C00,C01,...,C22,B0,B1,B2": the values of register 23, for Vn100Driver::WriteRegister(23, ..).
std::string Vn100MagCompensationValues(const Calibration& c);
// {"$VNWRG,23,C00,...,B2*CS", "$VNWNV*57"}: complete sentences without CR/LF.
std::vector<std::string> Vn100MagCompensationCommands(const Calibration& c);
// The script file: one command per line, CR LF line ends (what the sensor's port expects),
// after '#' comment lines with the notes (a sender passes on only the $VN lines).
std::string Vn100CommandScript(const Calibration& c, const ExportNotes& notes = {});
// Parses a script (checksums verified; blank lines and comments starting with #, % or // skipped)
// and returns C and B of its register-23 write.
Status ParseVn100CommandScript(const std::string& text, Eigen::Matrix3d* c, Eigen::Vector3d* b,
                               bool* has_write_settings);

// ---- ArduPilot -----------------------------------------------------------------------------

// "NAME,VALUE" lines (Mission Planner's format, '#' comments) with COMPASS_OFS_*, DIA_*, ODI_*,
// COMPASS_SCALE = 1, and comments giving k and the misalignment. compass_index 1 writes
// COMPASS_OFS_X etc., 2 COMPASS_OFS2_X, 3 COMPASS_OFS3_X.
Status ArduPilotParams(const Calibration& c, int compass_index, std::string* text,
                       const ExportNotes& notes = {});
struct ArduPilotCompass {
  Eigen::Vector3d offsets_mgauss = Eigen::Vector3d::Zero();  // COMPASS_OFS_*
  Eigen::Vector3d diagonals = Eigen::Vector3d::Ones();       // COMPASS_DIA_*
  Eigen::Vector3d offdiagonals = Eigen::Vector3d::Zero();    // COMPASS_ODI_*
  double scale_factor = 1.0;                                 // COMPASS_SCALE
  // From navfuse's comments (not ArduPilot parameters): S (m - b) = k R (field / 1000).
  double navfuse_scale = 1.0;
  Eigen::Matrix3d navfuse_rotation = Eigen::Matrix3d::Identity();
};
Status ParseArduPilotParams(const std::string& text, int compass_index, ArduPilotCompass* out);
// ArduPilot's correct_field on a raw sample in gauss; the result in milligauss.
Eigen::Vector3d ApplyArduPilot(const ArduPilotCompass& p, const Eigen::Vector3d& raw_gauss);

// ---- PX4 -----------------------------------------------------------------------------------

// QGroundControl parameter file (tab separated "1 1 NAME VALUE 9" rows) with CAL_MAG<i>_XOFF..,
// XSCALE.., XODIAG.. in gauss; comments give k and the misalignment as for ArduPilot.
Status Px4Params(const Calibration& c, int mag_index, std::string* text,
                 const ExportNotes& notes = {});
struct Px4Mag {
  Eigen::Vector3d offsets_gauss = Eigen::Vector3d::Zero();  // CAL_MAGn_[XYZ]OFF
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();          // CAL_MAGn_[XYZ]SCALE
  Eigen::Vector3d offdiagonal = Eigen::Vector3d::Zero();    // CAL_MAGn_[XYZ]ODIAG
  double navfuse_scale = 1.0;                               // S (m - b) = k R corrected
  Eigen::Matrix3d navfuse_rotation = Eigen::Matrix3d::Identity();
};
Status ParsePx4Params(const std::string& text, int mag_index, Px4Mag* out);
Eigen::Vector3d ApplyPx4(const Px4Mag& p, const Eigen::Vector3d& raw_gauss);

// ---- MATLAB --------------------------------------------------------------------------------

// A .m script assigning A (3x3) and b (1x3) for C = (D - b) * A.
std::string MatlabScript(const Calibration& c, const ExportNotes& notes = {});
Status ParseMatlabScript(const std::string& text, Eigen::Matrix3d* a, Eigen::RowVector3d* b);

// ---- all of them ---------------------------------------------------------------------------

// Writes calibration.json, calibration.yaml, vn100_mag_compensation.txt, ardupilot.param,
// px4.params, magcal.m into out_dir (which must exist). Names of the files written go to
// *written when given.
Status WriteCalibrationExports(const Calibration& c, const Calibration* sigma,
                               const CalibrationProvenance& p, const std::string& out_dir,
                               std::vector<std::string>* written = nullptr);

// ---- trajectories --------------------------------------------------------------------------

struct TrackPoint {
  double time_s = 0;  // Unix seconds (UTC)
  double lat_deg = 0, lon_deg = 0;
  double alt_m = std::numeric_limits<double>::quiet_NaN();  // NaN: unknown
};
// A named track ("GPS", "dead reckoning (baseline)", "smoother"). A point with NaN lat or lon
// is a gap: GPX starts a new <trkseg>, GeoJSON and KML a new line.
struct Track {
  std::string name;
  std::vector<TrackPoint> points;
};

// The rows of a trajectory.csv as a track (no altitude).
Track TrackFromTrajectory(const std::string& name, const Trajectory& t);

std::string TracksToGeoJson(const std::vector<Track>& tracks);  // FeatureCollection
std::string TracksToKml(const std::vector<Track>& tracks, const std::string& document_name);
std::string TracksToGpx(const std::vector<Track>& tracks, const std::string& creator);
// Long form: track,time_s,lat_deg,lon_deg,alt_m (one row per point, gaps left out).
std::string TracksToCsv(const std::vector<Track>& tracks);

// tracks.geojson, tracks.kml, tracks.gpx, tracks.csv into out_dir.
Status WriteTrackExports(const std::vector<Track>& tracks, const std::string& out_dir,
                         std::vector<std::string>* written = nullptr);

// "2024-03-24T17:59:43.227Z" (xsd:dateTime, UTC, milliseconds).
std::string IsoUtcTime(double unix_s);

}  // namespace navfuse
