// Planar receive-array geometry: antenna positions in the array frame, the
// azimuth range the layout can resolve, steering vectors, and the array's
// mounting pose on the robot.
//
// Convention (DESIGN §4): a plane wave arriving from azimuth theta (direction
// TOWARDS the source, counter-clockwise from the array's +x axis) reaches
// antenna m at (x_m, y_m) earlier by (x_m cos theta + y_m sin theta) / c than
// the array origin. Under the exp(-j 2 pi f tau) delay term that is the phase
//   a_m(theta) = exp(+j (2 pi / lambda) (x_m cos theta + y_m sin theta)).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace viwid::csi {

constexpr double kSpeedOfLight = 299792458.0;  // m/s
constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi].
double WrapAngle(double rad);

class ArrayGeometry {
 public:
  // The 19 mm square array. Antenna order (array frame, metres, h = side/2):
  //   0: (+h, +h)   1: (-h, +h)   2: (-h, -h)   3: (+h, -h)
  // i.e. counter-clockwise starting in the (+x, +y) quadrant. Full circle.
  static ArrayGeometry Square19mm();
  static ArrayGeometry Square(double side_m);

  // Uniform linear array along the array's y axis, centred on the origin;
  // antenna m at y_m = (m - (M-1)/2) * spacing (antenna 0 at the -y end).
  // Broadside is +x: azimuths in [-90 deg, 90 deg], front/back ambiguous
  // (a source at pi - theta gives the same phases).
  static ArrayGeometry UniformLinear(int num_antennas, double spacing_m);
  // The same at half the wavelength of the channel's centre frequency;
  // nullopt for an unknown channel or fewer than 2 antennas.
  static std::optional<ArrayGeometry> UniformLinearHalfWavelength(int num_antennas, int channel);

  // Any planar layout (2..16 antennas, finite, pairwise distinct positions).
  // Collinear layouts get the half-plane on the +x side of the line (or +y
  // for a line along x) and the ambiguity flag. nullopt + *error otherwise.
  static std::optional<ArrayGeometry> Custom(std::vector<Eigen::Vector2d> positions,
                                             std::string* error = nullptr);

  int num_antennas() const { return static_cast<int>(positions_.size()); }
  const std::vector<Eigen::Vector2d>& positions() const { return positions_; }

  // Linear (collinear) layouts cannot tell front from back.
  bool front_back_ambiguous() const { return ambiguous_; }
  // Azimuths searched: [center - half_width, center + half_width];
  // half_width = pi for a full circle.
  double search_center_rad() const { return search_center_; }
  double search_half_width_rad() const { return search_half_width_; }
  // Mirror image of an azimuth about the array axis (ambiguous layouts):
  // pi - theta for the linear preset.
  double Mirror(double azimuth_rad) const;

  // a(theta) at wavelength lambda (see the file comment). Unit-modulus entries.
  Eigen::VectorXcd Steering(double azimuth_rad, double wavelength_m) const;
  // Columns a(theta_g) for every azimuth of the list: M x G.
  Eigen::MatrixXcd SteeringMatrix(const std::vector<double>& azimuths_rad,
                                  double wavelength_m) const;

  // Mounting of the array on the robot: array frame -> body frame.
  const Eigen::Isometry3d& body_T_array() const { return body_T_array_; }
  void set_body_T_array(const Eigen::Isometry3d& t) { body_T_array_ = t; }

  std::string Describe() const;

 private:
  ArrayGeometry() = default;
  void Classify();  // sets the ambiguity flag and the search range

  std::vector<Eigen::Vector2d> positions_;
  bool ambiguous_ = false;
  double search_center_ = 0.0;
  double search_half_width_ = kPi;
  double axis_angle_ = 0.0;  // direction of the line (ambiguous layouts)
  Eigen::Isometry3d body_T_array_ = Eigen::Isometry3d::Identity();
};

}  // namespace viwid::csi
