// Configuration: text-format parsing with positioned errors, defaults by
// reflection, and range checks.
#include "viwid/io/config.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace viwid::io {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// Keeps the first error with its position (the parser's later errors are
// usually consequences of the first).
class FirstErrorCollector : public google::protobuf::io::ErrorCollector {
 public:
  explicit FirstErrorCollector(std::string source) : source_(std::move(source)) {}

  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!error_.empty()) return;
    // The tokenizer counts from 0; editors count from 1.
    std::ostringstream s;
    s << source_ << ":" << line + 1 << ":" << column + 1 << ": " << message;
    error_ = s.str();
  }
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}

  const std::string& error() const { return error_; }

 private:
  std::string source_;
  std::string error_;
};

void SetDefault(Message* msg, const Reflection* r, const FieldDescriptor* f) {
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      r->SetInt32(msg, f, f->default_value_int32());
      break;
    case FieldDescriptor::CPPTYPE_INT64:
      r->SetInt64(msg, f, f->default_value_int64());
      break;
    case FieldDescriptor::CPPTYPE_UINT32:
      r->SetUInt32(msg, f, f->default_value_uint32());
      break;
    case FieldDescriptor::CPPTYPE_UINT64:
      r->SetUInt64(msg, f, f->default_value_uint64());
      break;
    case FieldDescriptor::CPPTYPE_DOUBLE:
      r->SetDouble(msg, f, f->default_value_double());
      break;
    case FieldDescriptor::CPPTYPE_FLOAT:
      r->SetFloat(msg, f, f->default_value_float());
      break;
    case FieldDescriptor::CPPTYPE_BOOL:
      r->SetBool(msg, f, f->default_value_bool());
      break;
    case FieldDescriptor::CPPTYPE_ENUM:
      r->SetEnum(msg, f, f->default_value_enum());
      break;
    case FieldDescriptor::CPPTYPE_STRING:
      r->SetString(msg, f, f->default_value_string());
      break;
    case FieldDescriptor::CPPTYPE_MESSAGE:
      FillDefaults(r->MutableMessage(msg, f));
      break;
  }
}

// Collects the first range problem as "<path>: <problem>".
class Checker {
 public:
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  void Fail(const std::string& path, const std::string& problem) {
    if (error_.empty()) error_ = path + ": " + problem;
  }
  void Positive(const std::string& path, double v) {
    if (!(std::isfinite(v) && v > 0)) Fail(path, "must be a finite number > 0");
  }
  void NonNegative(const std::string& path, double v) {
    if (!(std::isfinite(v) && v >= 0)) Fail(path, "must be a finite number >= 0");
  }
  void Finite(const std::string& path, double v) {
    if (!std::isfinite(v)) Fail(path, "must be finite");
  }
  void AtLeast(const std::string& path, uint64_t v, uint64_t min) {
    if (v < min) Fail(path, "must be >= " + std::to_string(min));
  }
  void AtMost(const std::string& path, uint64_t v, uint64_t max) {
    if (v > max) Fail(path, "must be <= " + std::to_string(max));
  }
  // [min, max]: for values whose extremes would allocate without bound.
  void Between(const std::string& path, double v, double min, double max) {
    if (!(std::isfinite(v) && v >= min && v <= max)) {
      std::ostringstream range;
      range << "must be between " << min << " and " << max;
      Fail(path, range.str());
    }
  }
  void Endpoint(const std::string& path, const std::string& v) {
    if (!v.empty() && v.find("://") == std::string::npos) {
      Fail(path, "'" + v + "' is not a ZeroMQ endpoint (transport://address)");
    }
  }

 private:
  std::string error_;
};

void CheckEndpoints(const v1::EndpointConfig& e, Checker* c) {
  c->Endpoint("endpoints.input", e.input());
  c->Endpoint("endpoints.publish", e.publish());
  c->Endpoint("endpoints.control", e.control());
  // 0 would mean "unbounded" to ZeroMQ; queues must stay bounded (DESIGN §8).
  c->AtLeast("endpoints.input_hwm", static_cast<uint64_t>(std::max(e.input_hwm(), 0)), 1);
  c->AtLeast("endpoints.publish_hwm", static_cast<uint64_t>(std::max(e.publish_hwm(), 0)), 1);
  // CurveZMQ needs both halves: the server's secret and the clients it lets in.
  if (e.curve_secret_key_file().empty() != e.curve_allowed_clients_dir().empty()) {
    c->Fail("endpoints",
            "curve_secret_key_file and curve_allowed_clients_dir must be set together "
            "(CurveZMQ needs the server's secret key and the client keys it allows)");
  }
}

void CheckArray(const v1::ArrayConfig& a, Checker* c) {
  switch (a.layout()) {
    case v1::ArrayConfig::SQUARE_19MM:
    case v1::ArrayConfig::WIROS_SQUARE:
    case v1::ArrayConfig::WIROS_LINEAR:
    case v1::ArrayConfig::WIROS_LINEAR_SEQUENTIAL:
      break;
    case v1::ArrayConfig::LINEAR:
      c->AtLeast("array.num_antennas", a.num_antennas(), 2);
      if (a.num_antennas() > 16) c->Fail("array.num_antennas", "must be <= 16");
      c->NonNegative("array.linear_spacing_m", a.linear_spacing_m());
      break;
    case v1::ArrayConfig::CUSTOM:
      if (a.antenna_xy_size() % 2 != 0 || a.antenna_xy_size() < 4 || a.antenna_xy_size() > 32) {
        c->Fail("array.antenna_xy", "needs x, y pairs of 2..16 antennas");
      }
      for (double v : a.antenna_xy()) c->Finite("array.antenna_xy", v);
      break;
    default:
      c->Fail("array.layout", "must be SQUARE_19MM, LINEAR, CUSTOM, WIROS_SQUARE, WIROS_LINEAR or "
              "WIROS_LINEAR_SEQUENTIAL");
  }
  for (double v : {a.mount_x_m(), a.mount_y_m(), a.mount_z_m(), a.mount_roll_rad(),
                   a.mount_pitch_rad(), a.mount_yaw_rad()}) {
    c->Finite("array.mount_*", v);
  }
}

void CheckFrontend(const v1::FrontendConfig& f, Checker* c) {
  if (f.algorithm() == v1::FrontendConfig::ALGORITHM_UNSPECIFIED) {
    c->Fail("frontend.algorithm", "must be PCAB, FFT2D or MUSIC");
  }
  if (f.timestamp() == v1::FrontendConfig::TIMESTAMP_UNSPECIFIED) {
    c->Fail("frontend.timestamp", "must be WINDOW_CENTER or LAST_PACKET");
  }
  if (f.fft2d_peak() == v1::FrontendConfig::FFT2D_PEAK_UNSPECIFIED) {
    c->Fail("frontend.fft2d_peak", "must be STRONGEST or EARLIEST_STRONG");
  }
  c->Positive("frontend.window_s", f.window_s());
  c->AtLeast("frontend.min_window_packets", f.min_window_packets(), 1);
  c->AtLeast("frontend.max_window_packets", f.max_window_packets(),
             std::max<uint32_t>(f.min_window_packets(), 1));
  c->Positive("frontend.emit_rate_hz", f.emit_rate_hz());
  c->Finite("frontend.min_rssi_dbm", f.min_rssi_dbm());
  // The azimuth grid holds 2 pi / step steering vectors per array: 1e-4 rad
  // is ~63k (a few MB), far finer than any refinement needs.
  c->Between("frontend.grid_step_rad", f.grid_step_rad(), 1e-4, 0.5);
  // The 2D-FFT baseline keeps a delay profile per packet of the window.
  c->AtMost("frontend.max_window_packets", f.max_window_packets(), 100000);
  c->AtLeast("frontend.max_aps", f.max_aps(), 1);
}

void CheckEstimator(const v1::EstimatorConfig& e, Checker* c) {
  c->Positive("estimator.window_s", e.window_s());
  c->Positive("estimator.keyframe_interval_s", e.keyframe_interval_s());
  c->Positive("estimator.keyframe_translation_m", e.keyframe_translation_m());
  c->Positive("estimator.keyframe_rotation_rad", e.keyframe_rotation_rad());
  c->NonNegative("estimator.odom_sigma_trans_per_m", e.odom_sigma_trans_per_m());
  c->NonNegative("estimator.odom_sigma_rot_per_rad", e.odom_sigma_rot_per_rad());
  c->NonNegative("estimator.odom_sigma_rot_per_m", e.odom_sigma_rot_per_m());
  c->Positive("estimator.odom_sigma_trans_floor_m", e.odom_sigma_trans_floor_m());
  c->Positive("estimator.odom_sigma_rot_floor_rad", e.odom_sigma_rot_floor_rad());
  c->Positive("estimator.bearing_sigma_rad", e.bearing_sigma_rad());
  c->Finite("estimator.min_bearing_rssi_dbm", e.min_bearing_rssi_dbm());
  if (e.loss() == v1::EstimatorConfig::LOSS_UNSPECIFIED) {
    c->Fail("estimator.loss", "must be HUBER, CAUCHY or TRIVIAL");
  }
  c->Positive("estimator.loss_scale", e.loss_scale());
  c->Positive("estimator.gate_rad", e.gate_rad());
  if (e.vertical() == v1::EstimatorConfig::VERTICAL_UNSPECIFIED) {
    c->Fail("estimator.vertical", "must be GROUND, FOLLOW_ODOMETRY, GRAVITY_ONLY or FREE");
  }
  if (e.ap_init() == v1::EstimatorConfig::AP_INIT_UNSPECIFIED) {
    c->Fail("estimator.ap_init", "must be RSSI_PEAK or TRIANGULATION");
  }
  c->Finite("estimator.ap_height_m", e.ap_height_m());
  c->Positive("estimator.ap_height_sigma_m", e.ap_height_sigma_m());
  c->Positive("estimator.ap_dormant_after_s", e.ap_dormant_after_s());
  c->AtLeast("estimator.max_aps", e.max_aps(), 1);
  c->AtLeast("estimator.max_iterations", e.max_iterations(), 1);
  c->Positive("estimator.max_solve_time_s", e.max_solve_time_s());
  c->AtLeast("estimator.num_threads", e.num_threads(), 1);
}

void CheckRest(const v1::DaemonConfig& d, Checker* c) {
  c->Positive("persistence.checkpoint_interval_s", d.persistence().checkpoint_interval_s());
  for (const std::string& dir : d.persistence().map_dirs()) {
    if (dir.empty() || dir[0] != '/' || dir.find('\0') != std::string::npos) {
      c->Fail("persistence.map_dirs", "'" + dir.substr(0, 200) + "' is not an absolute path");
    }
  }
  const v1::LimitsConfig& l = d.limits();
  c->AtLeast("limits.max_message_bytes", l.max_message_bytes(), 1024);
  if (l.max_message_bytes() > (64u << 20)) c->Fail("limits.max_message_bytes", "must be <= 64 MiB");
  c->AtLeast("limits.queue_capacity", l.queue_capacity(), 1);
  c->NonNegative("limits.reorder_lateness_s", l.reorder_lateness_s());
  c->Positive("limits.max_future_s", l.max_future_s());
  c->NonNegative("limits.log_reject_interval_s", l.log_reject_interval_s());
  c->Positive("publish.status_interval_s", d.publish().status_interval_s());
  c->Positive("publish.map_interval_s", d.publish().map_interval_s());
}

}  // namespace

void FillDefaults(Message* msg) {
  const Reflection* r = msg->GetReflection();
  const google::protobuf::Descriptor* d = msg->GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    if (f->is_repeated()) continue;
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      FillDefaults(r->MutableMessage(msg, f));  // nested fields get their defaults too
    } else if (!r->HasField(*msg, f)) {
      SetDefault(msg, r, f);
    }
  }
}

v1::DaemonConfig DefaultDaemonConfig() {
  v1::DaemonConfig config;
  FillDefaults(&config);
  return config;
}

bool ParseDaemonConfig(const std::string& text, const std::string& source_name,
                       v1::DaemonConfig* out, std::string* error) {
  FirstErrorCollector errors(source_name);
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  // Defaults of the parser already refuse unknown fields and a singular field
  // given twice; say so explicitly since both are our documented behaviour.
  parser.AllowUnknownField(false);
  parser.AllowPartialMessage(false);
  v1::DaemonConfig parsed;
  if (!parser.ParseFromString(text, &parsed)) {
    *error = errors.error().empty() ? source_name + ": cannot parse configuration" : errors.error();
    return false;
  }
  FillDefaults(&parsed);
  *out = std::move(parsed);
  return true;
}

bool LoadDaemonConfig(const std::string& path, v1::DaemonConfig* out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot open config file " + path + ": " + std::strerror(errno);
    return false;
  }
  std::string text;
  char buf[4096];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > kMaxConfigBytes) {
      *error =
          "config file " + path + " is larger than " + std::to_string(kMaxConfigBytes) + " bytes";
      return false;
    }
  }
  if (in.bad()) {
    *error = "cannot read config file " + path;
    return false;
  }
  return ParseDaemonConfig(text, path, out, error);
}

bool CheckDaemonConfig(const v1::DaemonConfig& config, std::string* error) {
  Checker c;
  CheckEndpoints(config.endpoints(), &c);
  CheckArray(config.array(), &c);
  CheckFrontend(config.frontend(), &c);
  CheckEstimator(config.estimator(), &c);
  CheckRest(config, &c);
  if (!c.ok()) *error = c.error();
  return c.ok();
}

std::string ConfigToText(const v1::DaemonConfig& config) {
  std::string text;
  google::protobuf::TextFormat::Printer printer;
  printer.PrintToString(config, &text);
  return text;
}

}  // namespace viwid::io
