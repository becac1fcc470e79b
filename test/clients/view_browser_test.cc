// `viwid view` end to end: the real viwidd (the daemon tests' harness, ipc
// endpoints in a temporary directory) fed a simulated office run with raw
// CSI by the tool's own replay command; the real `viwid view` binary
// subscribed to it; Debian's chromium, headless, loading the page. The test
// reads the live DOM (the page's counters have ids) over the DevTools
// protocol: poses and APs arrive and grow, bearing rays and the status panel
// show, bad requests to the server are refused while the browser's stream
// goes on. Then `viwid view` of what `viwid record --bearings` recorded,
// with ground truth: the slider and the XY error. Screenshots go to
// <build>/test-output/view/ (the CI artifact).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "daemon_harness.h"
#include "headless_browser.h"
#include "raw_http.h"
#include "tool_runner.h"
#include "viwid/tool/text.h"

namespace viwid::tool {
namespace {

// The replay's speed over real time. A sanitizer build of viwidd is several
// times slower; at 8x its frontend falls behind and places fewer APs in the
// 100 s run than the test needs, so it gets the data at 3x.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr const char* kReplaySpeed = "3";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr const char* kReplaySpeed = "3";
#else
constexpr const char* kReplaySpeed = "8";
#endif
#else
constexpr const char* kReplaySpeed = "8";
#endif

using testing::ConnectLoopback;
using testing::HeadlessBrowser;
using testing::ReadFor;
using testing::Viwid;
using Clock = std::chrono::steady_clock;

// The `viwid` binary as a child process (the view must be a separate
// process: it installs signal handlers and runs until told to stop).
class ToolProcess {
 public:
  ToolProcess(std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), VIWID_TOOL_PATH);
    // Everything allocated before fork: the child of a threaded process may
    // only make async-signal-safe calls until exec.
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~ToolProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  // SIGINT, then the exit status (-1 if it did not exit within 10 s).
  int Stop() {
    ::kill(pid_, SIGINT);
    for (int i = 0; i < 200; ++i) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

bool WaitForFile(const std::string& path, std::chrono::seconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (std::ifstream(path).good()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// Polls the page until pred() holds or the timeout passes.
template <typename Pred>
bool WaitFor(Pred pred, std::chrono::seconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

int PortOf(const std::string& url) {  // http://127.0.0.1:PORT/
  const size_t colon = url.rfind(':');
  return std::atoi(url.c_str() + colon + 1);
}

std::string ReadReply(int fd, std::chrono::milliseconds timeout) {
  return ReadFor(fd, timeout, "\r\n");
}

// The status line the server answers `request` with.
std::string StatusLine(int port, const std::string& request) {
  const int fd = ConnectLoopback(port);
  if (fd < 0) return "connect failed";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  const std::string r = ReadReply(fd, std::chrono::seconds(5));
  ::close(fd);
  return r.substr(0, r.find("\r\n"));
}

std::string OutputDir() {
  const std::string dir = std::string(VIWID_TEST_OUTPUT_DIR) + "/view";
  std::system(("mkdir -p '" + dir + "'").c_str());
  return dir;
}

bool IsPng(const std::string& path, size_t min_bytes) {
  const std::string bytes = ReadFileText(path);
  return bytes.size() >= min_bytes && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

TEST(ViewInBrowser, LiveDaemonThenItsRecording) {
  daemon::testing::DaemonProcess d;
  const std::string dir = d.dir();
  const std::string rec = dir + "/office.viwidrec";
  // 100 s of the office with raw CSI: the frontend's bearings are published,
  // so the page gets rays as well as poses and APs.
  ASSERT_EQ(Viwid({"simulate", "--output", rec, "--duration", "100", "--seed", "4", "--csi",
                   "--csi-rate", "20", "--csi-bandwidth", "20"}),
            0);
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;

  const std::string url_file = dir + "/url.txt";
  ToolProcess view({"view", "--runtime-dir", d.runtime_dir(), "--listen", "127.0.0.1:0",
                    "--url-file", url_file, "--max-streams", "4"},
                   dir + "/view.log");
  ASSERT_TRUE(WaitForFile(url_file, std::chrono::seconds(20))) << ReadFileText(dir + "/view.log");
  const std::string url = Trim(ReadFileText(url_file));
  const int port = PortOf(url);
  // And the daemon's output recorded, for the second part.
  const std::string out_rec = dir + "/out.viwidrec";
  ToolProcess record({"record", "--runtime-dir", d.runtime_dir(), "--bearings", "--output", out_rec,
                      "--ready-file", dir + "/record.ready"},
                     dir + "/record.log");
  ASSERT_TRUE(WaitForFile(dir + "/record.ready", std::chrono::seconds(20)));

  HeadlessBrowser browser;
  ASSERT_TRUE(browser.Start(1400, 900, &error)) << error;
  ASSERT_TRUE(browser.Navigate(url, &error)) << error;
  ASSERT_TRUE(WaitFor([&] { return browser.Text("stream-state") == std::string("open"); },
                      std::chrono::seconds(20)))
      << browser.Text("stream-state").value_or("?");
  // The daemon publishes its status every second: the panel fills before any input.
  ASSERT_TRUE(WaitFor(
      [&] { return browser.Text("status").value_or("").find("received") != std::string::npos; },
      std::chrono::seconds(10)));
  // The turn self-check's overall verdict (Status.turn_consistency) is in it.
  EXPECT_NE(browser.Text("status").value_or("").find("turn check"), std::string::npos)
      << browser.Text("status").value_or("");

  // Replay faster than real time (8x: ~12 s), so the page sees the run unfold.
  std::atomic<int> replay_rc{-1};
  std::thread replay([&] {
    replay_rc = Viwid({"replay", rec, "--speed", kReplaySpeed, "--runtime-dir", d.runtime_dir()});
  });
  const auto number = [&](const char* id) { return browser.Number(id).value_or(-1); };
  ASSERT_TRUE(WaitFor([&] { return number("poses-received") > 50; }, std::chrono::seconds(20)));
  const double poses1 = number("poses-received"), points1 = number("trajectory-points");
  const double updates1 = number("updates-received"), aps1 = number("aps-positioned");

  // Bad requests while the stream runs: each refused with its status.
  const std::string host = "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
  const int slow = ConnectLoopback(port);  // never finishes its request: 408 after 5 s
  ::send(slow, "GET / HTTP/1.1\r\n", 16, MSG_NOSIGNAL);
  EXPECT_EQ(StatusLine(port, "GET /nope HTTP/1.1\r\n" + host + "\r\n"), "HTTP/1.1 404 Not Found");
  EXPECT_EQ(StatusLine(port, "GET /../../etc/passwd HTTP/1.1\r\n" + host + "\r\n"),
            "HTTP/1.1 404 Not Found");
  EXPECT_EQ(StatusLine(port, "DELETE / HTTP/1.1\r\n" + host + "\r\n"),
            "HTTP/1.1 405 Method Not Allowed");
  EXPECT_EQ(StatusLine(port, "\x16\x03\x01 not http\r\n\r\n"), "HTTP/1.1 400 Bad Request");
  EXPECT_EQ(StatusLine(port, "GET / HTTP/1.1\r\nHost: attacker.example:80\r\n\r\n"),
            "HTTP/1.1 403 Forbidden");
  EXPECT_EQ(StatusLine(port, "GET / HTTP/1.1\r\n" + host + "Cookie: " + std::string(1 << 20, 'c') +
                                 "\r\n\r\n"),
            "HTTP/1.1 431 Request Header Fields Too Large");
  // Many connections: beyond the cap (32) each is answered 503 and closed.
  // (All connected first, then read: the held ones must close well before
  // the request timeout, or they would be counted as timed out.)
  std::vector<int> held;
  for (int i = 0; i < 48; ++i) {
    const int fd = ConnectLoopback(port);
    if (fd >= 0) held.push_back(fd);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  int busy = 0;
  for (int fd : held) {
    if (ReadReply(fd, std::chrono::milliseconds(10)).rfind("HTTP/1.1 503", 0) == 0) ++busy;
  }
  EXPECT_GE(busy, 48 - 32);
  // Streams beyond --max-streams (4, the browser holds one): 503.
  std::vector<int> streams;
  for (auto& fd : held) ::close(fd);
  held.clear();
  int streams_refused = 0;
  for (int i = 0; i < 5; ++i) {
    const int fd = ConnectLoopback(port);
    const std::string req = "GET /events HTTP/1.1\r\n" + host + "\r\n";
    ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    if (ReadReply(fd, std::chrono::seconds(2)).rfind("HTTP/1.1 503", 0) == 0) ++streams_refused;
    streams.push_back(fd);
  }
  EXPECT_EQ(streams_refused, 2);
  for (int fd : streams) ::close(fd);
  EXPECT_EQ(ReadReply(slow, std::chrono::seconds(10)).rfind("HTTP/1.1 408", 0), 0u);
  ::close(slow);
  // The good page is still served, and the browser's stream went on.
  EXPECT_EQ(StatusLine(port, "GET / HTTP/1.1\r\n" + host + "\r\n"), "HTTP/1.1 200 OK");
  ASSERT_TRUE(
      WaitFor([&] { return number("updates-received") > updates1 + 5; }, std::chrono::seconds(10)));

  // Poses, trajectory and APs grow; rays appear while bearings arrive.
  ASSERT_TRUE(
      WaitFor([&] { return number("poses-received") > poses1 + 200; }, std::chrono::seconds(20)));
  EXPECT_GT(number("trajectory-points"), points1);
  EXPECT_TRUE(WaitFor([&] { return number("ray-count") > 0; }, std::chrono::seconds(20)));
  replay.join();
  ASSERT_EQ(replay_rc, 0);
  // The whole run: every pose the daemon published (one per odometry
  // message it took: 2001 at 20 Hz unless it dropped input), the APs the
  // daemon knows and more of them placed than early on (in 100 s, 26 m of
  // path, the estimator places two or three; the others are still buffering).
  // (The daemon is done when it published a pose per odometry message taken.)
  double published = -1, odometry = -2;
  ASSERT_TRUE(WaitFor(
      [&] {
        const auto st = d.Status();
        if (!st) return false;
        published =
            static_cast<double>(daemon::testing::MapValue(st->counters(), "published/pose"));
        odometry = static_cast<double>(daemon::testing::MapValue(st->received(), "odometry"));
        return published == odometry && number("poses-received") == published;
      },
      std::chrono::seconds(20)))
      << number("poses-received") << " on the page, " << published << " published, " << odometry
      << " odometry taken";
  EXPECT_GE(published, 1900);
  // The page lists every AP the daemon knows (four are simulated; on a slow
  // machine, e.g. under ASan, the frontend may not have heard the last one
  // before the run ends, so the daemon's own count is the reference).
  double known = -1;
  ASSERT_TRUE(WaitFor(
      [&] {
        const auto st = d.Status();
        if (st) known = st->num_aps();
        return known >= 2 && number("ap-count") == known;
      },
      std::chrono::seconds(10)))
      << number("ap-count") << " APs on the page, " << known << " known to the daemon";
  // The page shows the APs with a position that the daemon's map has, at
  // least one (normally two or three; a sanitizer build places fewer in
  // this short run). The daemon publishes its map once a second: the last
  // one may still come.
  int positioned = -1;
  EXPECT_TRUE(WaitFor(
      [&] {
        if (const auto map = d.GetMap()) positioned = daemon::testing::CountPositioned(*map);
        return positioned >= 1 && number("aps-positioned") == positioned;
      },
      std::chrono::seconds(10)))
      << number("aps-positioned") << " placed on the page, " << positioned << " in the map";
  const double aps_placed = number("aps-positioned");
  EXPECT_GT(aps_placed, aps1);
  EXPECT_EQ(browser.Text("page-error").value_or("?"), "");
  // Each AP's row: state and counters (accepted > 0).
  const auto rows = browser.Evaluate(
      "[...document.querySelectorAll('#ap-table tbody tr')].map(r => "
      "[...r.cells].map(c => c.textContent).join('|'))",
      &error);
  ASSERT_TRUE(rows) << error;
  EXPECT_NE(rows->find("|active|"), std::string::npos) << *rows;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // one more frame drawn
  const std::string out = OutputDir();
  ASSERT_TRUE(browser.Screenshot(out + "/view_live.png", &error)) << error;
  EXPECT_TRUE(IsPng(out + "/view_live.png", 20000));

  EXPECT_EQ(record.Stop(), 0) << ReadFileText(dir + "/record.log");
  EXPECT_EQ(view.Stop(), 0);
  const std::string log = ReadFileText(dir + "/view.log");
  // The refusals are counted by kind.
  EXPECT_NE(log.find(std::to_string(static_cast<int>(published)) + " poses;"), std::string::npos)
      << log;
  EXPECT_NE(log.find("2 unknown paths, 1 foreign hosts, 1 too large, 1 timed out"),
            std::string::npos)
      << log;

  // The recording, with ground truth: a time slider and the XY error.
  ToolProcess replay_view({"view", out_rec, "--groundtruth", dir + "/office.groundtruth.tum",
                           "--listen", "127.0.0.1:0", "--url-file", dir + "/url2.txt"},
                          dir + "/view2.log");
  ASSERT_TRUE(WaitForFile(dir + "/url2.txt", std::chrono::seconds(20)))
      << ReadFileText(dir + "/view2.log");
  ASSERT_TRUE(browser.Navigate(Trim(ReadFileText(dir + "/url2.txt")), &error)) << error;
  ASSERT_TRUE(WaitFor(
      [&] {
        return browser.Text("error-summary").value_or("").find("median") != std::string::npos;
      },
      std::chrono::seconds(20)))
      << browser.Text("error-summary").value_or("?");
  EXPECT_EQ(number("poses-received"), published);
  EXPECT_GE(number("aps-positioned"), aps_placed);  // the recorder heard the last map
  const double full = number("trajectory-points");
  EXPECT_GT(full, 100);
  // Half-way on the slider: half of the trajectory, the map of then.
  ASSERT_TRUE(
      browser.Evaluate("(() => { const s = document.getElementById('slider'); "
                       "s.value = 500; s.oninput(); return s.value; })()",
                       &error))
      << error;
  ASSERT_TRUE(
      WaitFor([&] { return number("trajectory-points") < full * 0.7; }, std::chrono::seconds(10)))
      << number("trajectory-points") << " of " << full;
  EXPECT_GT(number("trajectory-points"), full * 0.3);
  EXPECT_EQ(browser.Text("page-error").value_or("?"), "");
  ASSERT_TRUE(browser.Screenshot(out + "/view_recording.png", &error)) << error;
  EXPECT_TRUE(IsPng(out + "/view_recording.png", 20000));
  EXPECT_EQ(replay_view.Stop(), 0);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(5)), 0);
}

}  // namespace
}  // namespace viwid::tool
