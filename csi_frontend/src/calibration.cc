// Calibration file format (plain text, one record per line; '#' starts a
// comment; blank lines are ignored; numbers in C locale):
//
//   viwid-csi-calibration 1        # magic and format version (first record)
//   antennas 4                     # M
//   mode per_antenna               # or: per_subcarrier
//   # per_antenna: one line per antenna, every antenna exactly once
//   0 1.0 0.0                      # <antenna> <re> <im>
//   1 0.93 -0.31
//   ...
//   # per_subcarrier: one line per antenna x subcarrier, every pair exactly once,
//   # the same subcarrier set for every antenna
//   0 -122 1.0 0.0                 # <antenna> <subcarrier k> <re> <im>
//
// The gain multiplies the measured CSI: X_corrected = gain * X.
#include "viwid/csi/calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <istream>
#include <map>
#include <sstream>
#include <unistd.h>

namespace viwid::csi {

Calibration Calibration::Identity(int num_antennas) {
  Calibration c;
  c.gains_ = Eigen::MatrixXcd::Ones(num_antennas, 1);
  return c;
}

Calibration Calibration::PerAntenna(const std::vector<std::complex<double>>& gains) {
  Calibration c;
  c.gains_.resize(static_cast<Eigen::Index>(gains.size()), 1);
  for (size_t m = 0; m < gains.size(); ++m) c.gains_(static_cast<Eigen::Index>(m), 0) = gains[m];
  return c;
}

std::optional<Calibration> Calibration::PerSubcarrier(std::vector<int> subcarriers,
                                                      const Eigen::MatrixXcd& gains,
                                                      std::string* error) {
  auto fail = [error](const std::string& why) -> std::optional<Calibration> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (subcarriers.empty()) return fail("no subcarriers");
  if (gains.cols() != static_cast<Eigen::Index>(subcarriers.size()) || gains.rows() < 1) {
    return fail("gain table is not M x K");
  }
  for (size_t i = 1; i < subcarriers.size(); ++i) {
    if (subcarriers[i] <= subcarriers[i - 1]) return fail("subcarriers not strictly ascending");
  }
  Calibration c;
  c.subcarriers_ = std::move(subcarriers);
  c.gains_ = gains;
  return c;
}

int Calibration::ColumnFor(int k) const {
  if (subcarriers_.empty()) return 0;
  // Nearest listed subcarrier (the table is ascending).
  const auto it = std::lower_bound(subcarriers_.begin(), subcarriers_.end(), k);
  if (it == subcarriers_.begin()) return 0;
  if (it == subcarriers_.end()) return static_cast<int>(subcarriers_.size()) - 1;
  const int hi = static_cast<int>(it - subcarriers_.begin());
  return (*it - k) < (k - *(it - 1)) ? hi : hi - 1;
}

namespace {

bool GoodGain(double re, double im) {
  const double a = std::hypot(re, im);
  return std::isfinite(re) && std::isfinite(im) && a >= 1e-6 && a <= 1e6;
}

}  // namespace

CalibrationLoad ParseCalibration(std::istream& in, const std::string& source_name) {
  CalibrationLoad out;
  int line_no = 0;
  auto fail = [&](const std::string& why) {
    out.calibration.reset();
    out.error = source_name + ":" + std::to_string(line_no) + ": " + why;
    return out;
  };
  enum class Stage { kMagic, kAntennas, kMode, kBody } stage = Stage::kMagic;
  int antennas = 0;
  bool per_subcarrier = false;
  std::map<int, std::complex<double>> antenna_gain;             // per_antenna
  std::map<int, std::map<int, std::complex<double>>> table;     // k -> (m -> gain)
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    ls.imbue(std::locale::classic());
    std::string word;
    if (!(ls >> word)) continue;  // blank
    std::string rest;
    if (stage == Stage::kMagic) {
      int version = 0;
      if (word != "viwid-csi-calibration") return fail("expected 'viwid-csi-calibration 1'");
      if (!(ls >> version) || (ls >> rest)) return fail("bad version line");
      if (version != 1) return fail("unsupported version " + std::to_string(version));
      stage = Stage::kAntennas;
    } else if (stage == Stage::kAntennas) {
      if (word != "antennas" || !(ls >> antennas) || (ls >> rest)) {
        return fail("expected 'antennas <M>'");
      }
      if (antennas < 1 || antennas > 16) return fail("antennas must be 1..16");
      stage = Stage::kMode;
    } else if (stage == Stage::kMode) {
      std::string mode;
      if (word != "mode" || !(ls >> mode) || (ls >> rest)) return fail("expected 'mode <m>'");
      if (mode == "per_subcarrier") {
        per_subcarrier = true;
      } else if (mode != "per_antenna") {
        return fail("mode must be per_antenna or per_subcarrier, got '" + mode + "'");
      }
      stage = Stage::kBody;
    } else {
      std::istringstream vs(line);
      vs.imbue(std::locale::classic());
      int m = 0, k = 0;
      double re = 0, im = 0;
      if (!(vs >> m)) return fail("expected an antenna index");
      if (per_subcarrier && !(vs >> k)) return fail("expected '<antenna> <k> <re> <im>'");
      if (!(vs >> re >> im) || (vs >> rest)) {
        return fail(per_subcarrier ? "expected '<antenna> <k> <re> <im>'"
                                   : "expected '<antenna> <re> <im>'");
      }
      if (m < 0 || m >= antennas) return fail("antenna index out of range 0.." +
                                              std::to_string(antennas - 1));
      if (!GoodGain(re, im)) return fail("gain not finite or |gain| outside 1e-6..1e6");
      if (per_subcarrier) {
        if (k < -512 || k > 511) return fail("subcarrier index out of range -512..511");
        if (!table[k].emplace(m, std::complex<double>(re, im)).second) {
          return fail("duplicate antenna " + std::to_string(m) + " subcarrier " +
                      std::to_string(k));
        }
      } else if (!antenna_gain.emplace(m, std::complex<double>(re, im)).second) {
        return fail("duplicate antenna " + std::to_string(m));
      }
    }
  }
  if (in.bad()) return fail("read error");
  if (stage != Stage::kBody) return fail("incomplete header");
  if (!per_subcarrier) {
    if (static_cast<int>(antenna_gain.size()) != antennas) {
      return fail("expected " + std::to_string(antennas) + " antenna lines, got " +
                  std::to_string(antenna_gain.size()));
    }
    std::vector<std::complex<double>> g;
    for (const auto& [m, v] : antenna_gain) g.push_back(v);
    out.calibration = Calibration::PerAntenna(g);
    return out;
  }
  if (table.empty()) return fail("no gain lines");
  std::vector<int> ks;
  Eigen::MatrixXcd g(antennas, static_cast<Eigen::Index>(table.size()));
  for (const auto& [k, row] : table) {
    if (static_cast<int>(row.size()) != antennas) {
      return fail("subcarrier " + std::to_string(k) + " has " + std::to_string(row.size()) +
                  " of " + std::to_string(antennas) + " antennas");
    }
    for (const auto& [m, v] : row) g(m, static_cast<Eigen::Index>(ks.size())) = v;
    ks.push_back(k);
  }
  std::string error;
  out.calibration = Calibration::PerSubcarrier(std::move(ks), g, &error);
  if (!out.calibration) return fail(error);
  return out;
}

CalibrationLoad LoadCalibration(const std::string& path) {
  std::ifstream f(path);
  if (!f) {
    CalibrationLoad out;
    out.error = path + ": cannot open";
    return out;
  }
  return ParseCalibration(f, path);
}

std::string FormatCalibration(const Calibration& cal) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o << std::setprecision(17);
  o << "viwid-csi-calibration 1\n";
  o << "antennas " << cal.num_antennas() << "\n";
  o << "mode " << (cal.per_subcarrier() ? "per_subcarrier" : "per_antenna") << "\n";
  if (!cal.per_subcarrier()) {
    o << "# <antenna> <re> <im>\n";
    for (int m = 0; m < cal.num_antennas(); ++m) {
      o << m << " " << cal.gains()(m, 0).real() << " " << cal.gains()(m, 0).imag() << "\n";
    }
    return o.str();
  }
  o << "# <antenna> <subcarrier> <re> <im>\n";
  for (int m = 0; m < cal.num_antennas(); ++m) {
    for (size_t j = 0; j < cal.subcarriers().size(); ++j) {
      const std::complex<double> v = cal.gains()(m, static_cast<Eigen::Index>(j));
      o << m << " " << cal.subcarriers()[j] << " " << v.real() << " " << v.imag() << "\n";
    }
  }
  return o.str();
}

bool SaveCalibration(const Calibration& cal, const std::string& path, std::string* error) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << FormatCalibration(cal);
    f.flush();
    if (!f) {
      if (error) *error = tmp + ": write failed";
      std::remove(tmp.c_str());
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = path + ": rename failed";
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace viwid::csi
