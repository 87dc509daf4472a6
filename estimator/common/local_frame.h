// LocalFrame: WGS84 <-> local ENU (east, north, up) about an origin, the navigation frame of
// every estimator (GeographicLib LocalCartesian).
#pragma once

#include <Eigen/Core>
#include <memory>

namespace GeographicLib {
class LocalCartesian;
}

namespace navfuse {

class LocalFrame {
 public:
  LocalFrame(double lat0_deg, double lon0_deg, double h0_m = 0.0);
  ~LocalFrame();
  LocalFrame(const LocalFrame& other);
  LocalFrame& operator=(const LocalFrame& other);

  // [east, north, up] in metres.
  Eigen::Vector3d ToEnu(double lat_deg, double lon_deg, double h_m = 0.0) const;
  // Returns [lat_deg, lon_deg, h_m].
  Eigen::Vector3d ToGeodetic(const Eigen::Vector3d& enu_m) const;

  double lat0_deg() const { return lat0_deg_; }
  double lon0_deg() const { return lon0_deg_; }
  double h0_m() const { return h0_m_; }

 private:
  double lat0_deg_, lon0_deg_, h0_m_;
  std::unique_ptr<GeographicLib::LocalCartesian> lc_;
};

}  // namespace navfuse
