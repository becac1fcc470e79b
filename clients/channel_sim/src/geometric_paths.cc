// Image-source paths: the direct path and first- (optionally second-) order
// specular reflections off infinite planes, with exact per-antenna delays.
#include <cmath>

#include "viwid/sim/channel_sim.h"

namespace viwid::sim {
namespace {

using csi::kPi;
using csi::kSpeedOfLight;

struct Plane {
  Eigen::Vector3d p;
  Eigen::Vector3d n;  // unit
  double amplitude;
  double Side(const Eigen::Vector3d& x) const { return n.dot(x - p); }
  Eigen::Vector3d Mirror(const Eigen::Vector3d& x) const { return x - 2.0 * Side(x) * n; }
  // Point where segment a -> b crosses the plane (a, b on opposite sides).
  Eigen::Vector3d Cross(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const double sa = Side(a), sb = Side(b);
    return a + (sa / (sa - sb)) * (b - a);
  }
};

// Product of the transmission factors of every obstacle the leg crosses (xy).
double Transmission(const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& a3,
                    const Eigen::Vector3d& b3) {
  const Eigen::Vector2d a = a3.head<2>(), b = b3.head<2>();
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  double t = 1.0;
  for (const Obstacle& o : obstacles) {
    const Eigen::Vector2d r = b - a, s = o.b - o.a;
    const double den = cross(r, s);
    if (std::abs(den) < 1e-12) continue;  // parallel
    const double u = cross(o.a - a, s) / den;  // along the leg
    const double v = cross(o.a - a, r) / den;  // along the obstacle
    if (u > 1e-9 && u < 1.0 - 1e-9 && v >= 0.0 && v <= 1.0) t *= o.amplitude;
  }
  return t;
}

Path MakePath(const csi::ArrayGeometry& array, const Eigen::Isometry3d& world_T_array,
              const Eigen::Vector3d& image, double amplitude, double lambda) {
  Path p;
  const Eigen::Vector3d v = world_T_array.inverse() * image;
  p.azimuth_rad = std::atan2(v.y(), v.x());
  p.elevation_rad = std::atan2(v.z(), std::hypot(v.x(), v.y()));
  const double d = (image - world_T_array.translation()).norm();
  p.delay_s = d / kSpeedOfLight;
  // Free-space amplitude lambda / (4 pi d) times the reflection/obstacle factors.
  p.gain = amplitude * lambda / (4.0 * kPi * d);
  for (const Eigen::Vector2d& xy : array.positions()) {
    const Eigen::Vector3d antenna = world_T_array * Eigen::Vector3d(xy.x(), xy.y(), 0.0);
    p.antenna_delay_s.push_back((image - antenna).norm() / kSpeedOfLight);
  }
  return p;
}

}  // namespace

std::vector<Reflector> BoxRoom(double x0, double y0, double x1, double y1, double z0, double z1,
                               double wall_amplitude, double floor_amplitude) {
  std::vector<Reflector> r;
  r.push_back({Eigen::Vector3d(x0, 0, 0), Eigen::Vector3d::UnitX(), wall_amplitude});
  r.push_back({Eigen::Vector3d(x1, 0, 0), Eigen::Vector3d::UnitX(), wall_amplitude});
  r.push_back({Eigen::Vector3d(0, y0, 0), Eigen::Vector3d::UnitY(), wall_amplitude});
  r.push_back({Eigen::Vector3d(0, y1, 0), Eigen::Vector3d::UnitY(), wall_amplitude});
  r.push_back({Eigen::Vector3d(0, 0, z0), Eigen::Vector3d::UnitZ(), floor_amplitude});
  r.push_back({Eigen::Vector3d(0, 0, z1), Eigen::Vector3d::UnitZ(), floor_amplitude});
  return r;
}

double TrueAzimuth(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& source) {
  const Eigen::Vector3d v = world_T_array.inverse() * source;
  return std::atan2(v.y(), v.x());
}

PathSet GeometricPaths(const csi::ArrayGeometry& array, const Eigen::Isometry3d& world_T_array,
                       const Eigen::Vector3d& source, const Scene& scene,
                       double center_frequency_hz) {
  const double lambda = kSpeedOfLight / center_frequency_hz;
  const double tx = std::sqrt(std::pow(10.0, scene.tx_power_dbm / 10.0));  // sqrt(mW)
  const Eigen::Vector3d rx = world_T_array.translation();
  PathSet set;
  Path direct = MakePath(array, world_T_array, source, tx * Transmission(scene.obstacles, source, rx), lambda);
  direct.direct = true;
  set.paths.push_back(direct);

  std::vector<Plane> planes;
  for (const Reflector& r : scene.reflectors) {
    if (!(r.normal.norm() > 0.0)) continue;
    planes.push_back({r.point, r.normal.normalized(), r.amplitude});
  }
  for (size_t i = 0; i < planes.size(); ++i) {
    const Plane& a = planes[i];
    // Source and receiver must be on the same side (strictly) of the plane.
    if (a.Side(source) * a.Side(rx) <= 0.0) continue;
    const Eigen::Vector3d image = a.Mirror(source);
    const Eigen::Vector3d hit = a.Cross(rx, image);
    const double t = Transmission(scene.obstacles, source, hit) * Transmission(scene.obstacles, hit, rx);
    // A reflection off a denser medium flips the sign: coefficient -amplitude.
    set.paths.push_back(MakePath(array, world_T_array, image, -a.amplitude * tx * t, lambda));
    if (!scene.second_order) continue;
    for (size_t j = 0; j < planes.size(); ++j) {
      if (j == i) continue;
      const Plane& b = planes[j];
      const Eigen::Vector3d image2 = b.Mirror(image);
      if (b.Side(rx) * b.Side(image2) >= 0.0) continue;  // second bounce must be real
      const Eigen::Vector3d hit2 = b.Cross(rx, image2);
      if (a.Side(hit2) * a.Side(image) >= 0.0) continue;  // then towards plane a
      const Eigen::Vector3d hit1 = a.Cross(hit2, image);
      if (a.Side(source) * a.Side(hit2) <= 0.0) continue;
      const double t2 = Transmission(scene.obstacles, source, hit1) *
                        Transmission(scene.obstacles, hit1, hit2) *
                        Transmission(scene.obstacles, hit2, rx);
      set.paths.push_back(MakePath(array, world_T_array, image2,
                                   a.amplitude * b.amplitude * tx * t2, lambda));
    }
  }
  return set;
}

}  // namespace viwid::sim
