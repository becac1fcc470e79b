#include "viwid/csi/array_geometry.h"

#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "viwid/csi/subcarriers.h"

namespace viwid::csi {

double WrapAngle(double rad) {
  if (!std::isfinite(rad)) return rad;
  double r = std::remainder(rad, 2.0 * kPi);  // [-pi, pi]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

ArrayGeometry ArrayGeometry::Square19mm() { return Square(0.019); }

ArrayGeometry ArrayGeometry::Square(double side_m) {
  const double h = 0.5 * side_m;
  ArrayGeometry g;
  g.positions_ = {{h, h}, {-h, h}, {-h, -h}, {h, -h}};
  g.Classify();
  return g;
}

ArrayGeometry ArrayGeometry::UniformLinear(int num_antennas, double spacing_m) {
  ArrayGeometry g;
  for (int m = 0; m < num_antennas; ++m) {
    g.positions_.emplace_back(0.0, (m - 0.5 * (num_antennas - 1)) * spacing_m);
  }
  g.Classify();
  return g;
}

std::optional<ArrayGeometry> ArrayGeometry::UniformLinearHalfWavelength(int num_antennas,
                                                                        int channel) {
  const std::optional<double> fc = ChannelCenterFrequencyHz(channel);
  if (!fc || num_antennas < 2 || num_antennas > 16) return std::nullopt;
  return UniformLinear(num_antennas, 0.5 * kSpeedOfLight / *fc);
}

std::optional<ArrayGeometry> ArrayGeometry::Custom(std::vector<Eigen::Vector2d> positions,
                                                   std::string* error) {
  auto fail = [error](const std::string& why) -> std::optional<ArrayGeometry> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (positions.size() < 2 || positions.size() > 16) {
    return fail("array needs 2..16 antennas, got " + std::to_string(positions.size()));
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) return fail("antenna " + std::to_string(i) + " not finite");
    if (positions[i].norm() > 1.0) {
      return fail("antenna " + std::to_string(i) + " more than 1 m from the array origin");
    }
    for (size_t j = 0; j < i; ++j) {
      if ((positions[i] - positions[j]).norm() < 1e-4) {
        return fail("antennas " + std::to_string(j) + " and " + std::to_string(i) +
                    " closer than 0.1 mm");
      }
    }
  }
  ArrayGeometry g;
  g.positions_ = std::move(positions);
  g.Classify();
  return g;
}

void ArrayGeometry::Classify() {
  // Collinear iff the scatter matrix of the positions has rank 1.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : positions_) mean += p;
  mean /= static_cast<double>(positions_.size());
  Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
  for (const auto& p : positions_) s += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(s);
  const double small = es.eigenvalues()(0), large = es.eigenvalues()(1);
  ambiguous_ = small <= 1e-10 * large;
  if (!ambiguous_) {
    search_center_ = 0.0;
    search_half_width_ = kPi;
    return;
  }
  Eigen::Vector2d axis = es.eigenvectors().col(1);
  // Broadside normal = axis rotated by -90 deg; choose the sign that makes
  // it point to +x (or +y for a line along x): +x for the linear preset.
  Eigen::Vector2d normal(axis.y(), -axis.x());
  if (normal.x() < -1e-12 || (std::abs(normal.x()) <= 1e-12 && normal.y() < 0)) normal = -normal;
  search_center_ = std::atan2(normal.y(), normal.x());
  search_half_width_ = 0.5 * kPi;
  axis_angle_ = search_center_ + 0.5 * kPi;
}

double ArrayGeometry::Mirror(double azimuth_rad) const {
  // Reflection about the line at angle alpha: theta -> 2 alpha - theta.
  return WrapAngle(2.0 * axis_angle_ - azimuth_rad);
}

Eigen::VectorXcd ArrayGeometry::Steering(double azimuth_rad, double wavelength_m) const {
  const double k = 2.0 * kPi / wavelength_m;
  const double c = std::cos(azimuth_rad), s = std::sin(azimuth_rad);
  Eigen::VectorXcd a(num_antennas());
  for (int m = 0; m < num_antennas(); ++m) {
    a(m) = std::polar(1.0, k * (positions_[m].x() * c + positions_[m].y() * s));
  }
  return a;
}

Eigen::MatrixXcd ArrayGeometry::SteeringMatrix(const std::vector<double>& azimuths_rad,
                                               double wavelength_m) const {
  Eigen::MatrixXcd a(num_antennas(), static_cast<Eigen::Index>(azimuths_rad.size()));
  for (size_t g = 0; g < azimuths_rad.size(); ++g) {
    a.col(static_cast<Eigen::Index>(g)) = Steering(azimuths_rad[g], wavelength_m);
  }
  return a;
}

std::string ArrayGeometry::Describe() const {
  std::ostringstream o;
  o << num_antennas() << " antennas (";
  for (int m = 0; m < num_antennas(); ++m) {
    o << (m ? "; " : "") << positions_[m].x() << "," << positions_[m].y();
  }
  o << ") m, " << (ambiguous_ ? "linear, front/back ambiguous" : "planar, full circle");
  return o.str();
}

}  // namespace viwid::csi
