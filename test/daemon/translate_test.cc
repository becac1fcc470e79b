// proto <-> core translation and DaemonConfig -> core options.
#include "viwid/daemon/translate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "viwid/daemon/pipeline_options.h"
#include "viwid/io/config.h"

namespace viwid::daemon {
namespace {

TEST(Translate, PoseRoundTripNormalizesQuaternion) {
  v1::Pose p;
  p.mutable_position()->set_x(1);
  p.mutable_position()->set_y(-2);
  p.mutable_position()->set_z(0.5);
  // 90 deg about z, slightly off unit norm (the validators allow 1e-3).
  const double s = std::sqrt(0.5) * 1.0005;
  p.mutable_orientation()->set_z(s);
  p.mutable_orientation()->set_w(s);
  const Eigen::Isometry3d t = ToIsometry(p);
  EXPECT_NEAR((t.rotation() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0,
              1e-12);
  v1::Pose back;
  ToProto(t, &back);
  EXPECT_NEAR(back.position().y(), -2, 1e-12);
  EXPECT_NEAR(back.orientation().z(), std::sqrt(0.5), 1e-12);
  EXPECT_GE(back.orientation().w(), 0);
}

TEST(Translate, OdometryCovarianceRowMajor) {
  v1::Odometry o;
  o.set_timestamp_ns(42);
  o.mutable_pose()->mutable_orientation()->set_w(1);
  for (int i = 0; i < 36; ++i) o.add_increment_covariance(i);
  est::OdometrySample s = ToOdometrySample(o);
  EXPECT_EQ(s.t_ns, 42);
  ASSERT_TRUE(s.increment_covariance.has_value());
  EXPECT_EQ((*s.increment_covariance)(1, 2), 8.0);
  o.clear_increment_covariance();
  EXPECT_FALSE(ToOdometrySample(o).increment_covariance.has_value());
}

TEST(Translate, CsiTableAndValues) {
  v1::CsiPacket c;
  c.set_timestamp_ns(7);
  c.set_transmitter_mac("aa:bb:cc:dd:ee:ff");
  c.set_bandwidth(v1::BANDWIDTH_20MHZ);
  c.set_subcarrier_table(v1::SUBCARRIER_TABLE_VHT20_DATA);
  c.set_num_rx(4);
  c.set_num_tx(1);
  for (int i = 0; i < 52 * 4; ++i) {
    c.add_csi(static_cast<float>(i));
    c.add_csi(-static_cast<float>(i));
  }
  csi::CsiPacket out;
  std::string error;
  ASSERT_TRUE(ToCsiPacket(c, &out, &error)) << error;
  ASSERT_EQ(out.subcarriers.size(), 52u);
  EXPECT_EQ(out.subcarriers.front(), -28);
  ASSERT_EQ(out.h.size(), 52u * 4u);
  EXPECT_EQ(out.h[5], std::complex<float>(5.f, -5.f));
  c.mutable_csi()->RemoveLast();
  EXPECT_FALSE(ToCsiPacket(c, &out, &error));
}

TEST(Translate, ApMapRoundTripAndRefusals) {
  std::vector<est::ApEstimate> aps(2);
  aps[0].ap_id = "ap-0";
  aps[0].position = {1, 2, 3};
  aps[0].covariance = Eigen::Matrix3d::Identity() * 0.25;
  aps[0].observations = 10;
  aps[0].state = est::ApState::kActive;
  aps[1].ap_id = "ap-1";
  aps[1].state = est::ApState::kDormant;
  v1::ApMap m;
  ToProto(aps, 99, &m);
  EXPECT_EQ(m.frame_id(), "map");
  std::vector<est::ApEstimate> back;
  std::string error;
  ASSERT_TRUE(FromProto(m, 10, &back, &error)) << error;
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].position, aps[0].position);
  EXPECT_EQ(back[0].covariance, aps[0].covariance);
  EXPECT_EQ(back[0].state, est::ApState::kActive);
  EXPECT_EQ(back[1].state, est::ApState::kDormant);

  EXPECT_FALSE(FromProto(m, 1, &back, &error));  // over the AP limit
  v1::ApMap bad = m;
  bad.mutable_aps(1)->set_ap_mac("ap-0");
  EXPECT_FALSE(FromProto(bad, 10, &back, &error));
  EXPECT_NE(error.find("repeated"), std::string::npos);
  bad = m;
  bad.mutable_aps(0)->mutable_position()->set_x(NAN);
  EXPECT_FALSE(FromProto(bad, 10, &back, &error));
  bad = m;
  bad.mutable_aps(0)->set_covariance(0, -1.0);
  EXPECT_FALSE(FromProto(bad, 10, &back, &error));
  bad = m;
  bad.mutable_aps(0)->add_covariance(1.0);
  EXPECT_FALSE(FromProto(bad, 10, &back, &error));
}

TEST(PipelineOptions, DefaultsCopyEveryCoreField) {
  v1::DaemonConfig config = io::DefaultDaemonConfig();
  config.mutable_estimator()->set_window_s(33);
  config.mutable_estimator()->set_loss(v1::EstimatorConfig::CAUCHY);
  config.mutable_estimator()->set_pose_covariance(false);
  config.mutable_frontend()->set_min_rssi_dbm(-70);
  config.mutable_frontend()->set_max_aps(17);
  config.mutable_limits()->set_reorder_lateness_s(0.25);
  config.mutable_array()->set_mount_x_m(0.1);
  config.mutable_array()->set_mount_yaw_rad(M_PI / 2);
  PipelineOptions o;
  std::string error;
  ASSERT_TRUE(MakePipelineOptions(config, &o, &error)) << error;
  EXPECT_EQ(o.estimator.window_s, 33);
  EXPECT_EQ(o.estimator.loss, est::RobustLoss::kCauchy);
  EXPECT_FALSE(o.estimator.pose_covariance);
  EXPECT_EQ(o.frontend.min_rssi_dbm, -70);
  EXPECT_EQ(o.frontend.max_transmitters, 17);
  EXPECT_EQ(o.ordering.lateness_ns, 250'000'000);
  EXPECT_EQ(o.ordering.max_future_ns, 10'000'000'000);
  // The mounting reaches both the estimator (body_T_array) and the array.
  const Eigen::Vector3d x_in_body = o.estimator.body_T_array * Eigen::Vector3d::UnitX();
  EXPECT_NEAR((x_in_body - Eigen::Vector3d(0.1, 1, 0)).norm(), 0, 1e-12);
  EXPECT_TRUE(o.array.body_T_array.isApprox(o.estimator.body_T_array));
  PipelineOptions defaults;
  ASSERT_TRUE(MakePipelineOptions(io::DefaultDaemonConfig(), &defaults, &error)) << error;
  EXPECT_TRUE(defaults.estimator.pose_covariance);  // on unless configured off
}

// The estimator options as numbers, to compare two translations.
std::vector<double> EstimatorOptionValues(const est::EstimatorOptions& o) {
  return {o.window_s, static_cast<double>(o.max_keyframes), o.keyframe_interval_s,
          o.keyframe_translation_m, o.keyframe_rotation_rad, o.odom_sigma_trans_per_m,
          o.odom_sigma_rot_per_rad, o.odom_sigma_rot_per_m, o.odom_sigma_trans_floor_m,
          o.odom_sigma_rot_floor_rad, o.bearing_sigma_rad, o.min_rssi_dbm,
          static_cast<double>(o.loss), o.loss_scale, o.gate_rad,
          static_cast<double>(o.thin_bearings_per_keyframe), static_cast<double>(o.ap_init),
          o.ap_height_m, o.ap_height_sigma_m, o.ap_dormant_after_s,
          static_cast<double>(o.max_aps), o.ap_bias_sigma_rad,
          static_cast<double>(o.max_iterations), o.max_solve_time_s,
          static_cast<double>(o.num_threads), static_cast<double>(o.pose_covariance),
          static_cast<double>(o.vertical)};
}

// Every EstimatorConfig field reaches the estimator: changing any one of
// them (found by reflection, so a field added later is covered) changes the
// translated options. A field the daemon forgot to copy (ap_bias_sigma_rad
// was) would be accepted and silently ignored.
TEST(PipelineOptions, EveryEstimatorFieldIsTranslated) {
  const v1::DaemonConfig defaults = io::DefaultDaemonConfig();
  PipelineOptions base;
  std::string error;
  ASSERT_TRUE(MakePipelineOptions(defaults, &base, &error)) << error;
  const std::vector<double> base_values = EstimatorOptionValues(base.estimator);
  const google::protobuf::Descriptor* d = v1::EstimatorConfig::descriptor();
  ASSERT_GT(d->field_count(), 20);
  for (int i = 0; i < d->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* f = d->field(i);
    // The other values of the field to try (any one must change the options).
    std::vector<v1::DaemonConfig> tries;
    auto with = [&](const std::function<void(v1::EstimatorConfig*,
                                             const google::protobuf::Reflection*)>& set) {
      v1::DaemonConfig c = defaults;
      set(c.mutable_estimator(), c.estimator().GetReflection());
      tries.push_back(c);
    };
    switch (f->cpp_type()) {
      case google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE:
        with([&](auto* m, auto* r) { r->SetDouble(m, f, r->GetDouble(*m, f) * 1.5 + 0.25); });
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_UINT32:
        with([&](auto* m, auto* r) { r->SetUInt32(m, f, r->GetUInt32(*m, f) + 2); });
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_BOOL:
        with([&](auto* m, auto* r) { r->SetBool(m, f, !r->GetBool(*m, f)); });
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_ENUM:
        for (int v = 0; v < f->enum_type()->value_count(); ++v) {
          with([&](auto* m, auto* r) { r->SetEnum(m, f, f->enum_type()->value(v)); });
        }
        break;
      default:
        ADD_FAILURE() << f->name() << ": a field type this test does not know";
    }
    bool changed = false;
    for (const v1::DaemonConfig& c : tries) {
      PipelineOptions o;
      ASSERT_TRUE(MakePipelineOptions(c, &o, &error)) << f->name() << ": " << error;
      changed = changed || EstimatorOptionValues(o.estimator) != base_values;
    }
    EXPECT_TRUE(changed) << "estimator." << f->name() << " does not reach EstimatorOptions";
  }
}

TEST(PipelineOptions, ArrayLayouts) {
  v1::DaemonConfig config = io::DefaultDaemonConfig();
  config.mutable_array()->set_layout(v1::ArrayConfig::CUSTOM);
  for (double v : {0.0, 0.0, 0.02, 0.0, 0.0, 0.02}) config.mutable_array()->add_antenna_xy(v);
  PipelineOptions o;
  std::string error;
  ASSERT_TRUE(MakePipelineOptions(config, &o, &error)) << error;
  auto g = BuildArrayGeometry(o.array, 0, &error);
  ASSERT_TRUE(g.has_value()) << error;
  EXPECT_EQ(g->num_antennas(), 3);

  config.mutable_array()->add_antenna_xy(1.0);  // odd count
  EXPECT_FALSE(MakePipelineOptions(config, &o, &error));

  config = io::DefaultDaemonConfig();
  config.mutable_array()->set_layout(v1::ArrayConfig::LINEAR);
  config.mutable_array()->set_num_antennas(4);
  ASSERT_TRUE(MakePipelineOptions(config, &o, &error)) << error;
  // Half-wavelength spacing waits for a channel.
  EXPECT_FALSE(BuildArrayGeometry(o.array, 0, &error).has_value());
  auto lin = BuildArrayGeometry(o.array, 42, &error);
  ASSERT_TRUE(lin.has_value()) << error;
  EXPECT_TRUE(lin->front_back_ambiguous());

  config.mutable_frontend()->set_calibration_file("/nonexistent/cal.txt");
  EXPECT_FALSE(MakePipelineOptions(config, &o, &error));
  EXPECT_NE(error.find("calibration_file"), std::string::npos);
}

}  // namespace
}  // namespace viwid::daemon
