#include "estimator/common/local_frame.h"

#include <GeographicLib/LocalCartesian.hpp>

namespace navfuse {

LocalFrame::LocalFrame(double lat0_deg, double lon0_deg, double h0_m)
    : lat0_deg_(lat0_deg),
      lon0_deg_(lon0_deg),
      h0_m_(h0_m),
      lc_(std::make_unique<GeographicLib::LocalCartesian>(lat0_deg, lon0_deg, h0_m)) {}
LocalFrame::~LocalFrame() = default;
LocalFrame::LocalFrame(const LocalFrame& o) : LocalFrame(o.lat0_deg_, o.lon0_deg_, o.h0_m_) {}
LocalFrame& LocalFrame::operator=(const LocalFrame& o) {
  if (this != &o) {
    lat0_deg_ = o.lat0_deg_;
    lon0_deg_ = o.lon0_deg_;
    h0_m_ = o.h0_m_;
    lc_ = std::make_unique<GeographicLib::LocalCartesian>(lat0_deg_, lon0_deg_, h0_m_);
  }
  return *this;
}

Eigen::Vector3d LocalFrame::ToEnu(double lat_deg, double lon_deg, double h_m) const {
  Eigen::Vector3d enu;
  lc_->Forward(lat_deg, lon_deg, h_m, enu.x(), enu.y(), enu.z());
  return enu;
}

Eigen::Vector3d LocalFrame::ToGeodetic(const Eigen::Vector3d& enu_m) const {
  Eigen::Vector3d g;
  lc_->Reverse(enu_m.x(), enu_m.y(), enu_m.z(), g.x(), g.y(), g.z());
  return g;
}

}  // namespace navfuse
