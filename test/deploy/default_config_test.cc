// deploy/viwidd.textproto, the configuration installed as
// /etc/viwid/viwidd.textproto: it parses and passes the daemon's checks as
// shipped (everything commented out = every default), and its commented
// settings are exactly the defaults, every field of DaemonConfig once, so the
// file documents what the daemon really does.
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "deploy_util.h"
#include "viwid/io/config.h"

namespace viwid::deploy_test {
namespace {

std::string ConfigPath() { return BuildPaths::SourceDir() + "/deploy/viwidd.textproto"; }

// "  #window_s: 20" -> "  window_s: 20"; explanations ("# ...") stay comments.
std::string Uncommented(const std::string& text) {
  static const std::regex setting(R"(^(\s*)#([a-z][a-z0-9_]*\s*:.*)$)");
  std::string out;
  for (const std::string& line : SplitLines(text)) {
    out += std::regex_replace(line, setting, "$1$2") + "\n";
  }
  return out;
}

TEST(DefaultConfig, ParsesAsShippedAndIsAllDefaults) {
  v1::DaemonConfig config;
  std::string error;
  ASSERT_TRUE(io::LoadDaemonConfig(ConfigPath(), &config, &error)) << error;
  EXPECT_TRUE(io::CheckDaemonConfig(config, &error)) << error;
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(config, io::DefaultDaemonConfig()))
      << "as shipped, the file must change no default:\n"
      << io::ConfigToText(config);
}

TEST(DefaultConfig, CommentedSettingsAreExactlyEveryDefault) {
  const std::string text = Uncommented(ReadFile(ConfigPath()));
  ASSERT_FALSE(text.empty());
  // Parsed without filling defaults: a field the file omits stays unset and
  // then differs from DefaultDaemonConfig(), which sets every singular field;
  // a field given twice is a parse error. (array.antenna_xy, repeated and
  // without a default, is described in prose.)
  v1::DaemonConfig config;
  google::protobuf::TextFormat::Parser parser;
  ASSERT_TRUE(parser.ParseFromString(text, &config)) << "the uncommented file:\n" << text;
  std::string report;
  google::protobuf::util::MessageDifferencer diff;
  diff.ReportDifferencesToString(&report);
  EXPECT_TRUE(diff.Compare(io::DefaultDaemonConfig(), config))
      << "commented settings vs the defaults (left: default, right: file):\n"
      << report;
}

TEST(DefaultConfig, ViwiddAcceptsItAndResolvesTheSystemdDirectories) {
  const CommandResult r = RunCommand(
      {BuildPaths::Viwidd(), "--config", ConfigPath(), "--print_config"}, std::chrono::seconds(20),
      {{"RUNTIME_DIRECTORY", "/run/viwid"}, {"STATE_DIRECTORY", "/var/lib/viwid"}});
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("# resolved: control ipc:///run/viwid/control.sock"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("# resolved: state_dir /var/lib/viwid"), std::string::npos) << r.output;
}

TEST(DefaultConfig, ViwiddRejectsABrokenCopyNamingTheLine) {
  // The check above can fail: the same file with one bad value is refused.
  TempDir dir("config");
  std::string text = ReadFile(ConfigPath());
  const std::string good = "  #window_s: 20\n";
  const size_t at = text.find(good);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, good.size(), "  window_s: twenty\n");
  ASSERT_TRUE(WriteFile(dir.path() + "/bad.textproto", text));
  const CommandResult r = RunCommand(
      {BuildPaths::Viwidd(), "--config", dir.path() + "/bad.textproto", "--print_config"});
  EXPECT_EQ(r.exit_status, 1) << r.output;
  EXPECT_NE(r.output.find("bad.textproto:"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace viwid::deploy_test
