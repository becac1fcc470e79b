#include "headless_browser.h"

#include <fcntl.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

namespace viwid::tool::testing {

namespace {

std::string JsonQuote(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

bool ParseJson(const std::string& text, google::protobuf::Value* value) {
  return google::protobuf::util::JsonStringToMessage(text, value).ok();
}

const google::protobuf::Value* Field(const google::protobuf::Value& v, const std::string& key) {
  if (!v.has_struct_value()) return nullptr;
  const auto& f = v.struct_value().fields();
  const auto it = f.find(key);
  return it == f.end() ? nullptr : &it->second;
}

}  // namespace

std::optional<std::string> DecodeBase64(const std::string& text) {
  std::string out;
  int bits = 0;
  uint32_t acc = 0;
  for (const char c : text) {
    int v;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    else if (c == '=')
      break;
    else
      return std::nullopt;
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  return out;
}

HeadlessBrowser::~HeadlessBrowser() {
  if (pid_ > 0) {
    std::string ignored;
    Call("Browser.close", "{}", true, &ignored, std::chrono::seconds(2));
    for (int i = 0; i < 40; ++i) {
      if (::waitpid(pid_, nullptr, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (pid_ > 0) {
      ::kill(-pid_, SIGKILL);  // the browser's own process group: it and its helpers
      ::waitpid(pid_, nullptr, 0);
    }
  }
  if (to_browser_ >= 0) ::close(to_browser_);
  if (from_browser_ >= 0) ::close(from_browser_);
  if (!profile_dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(profile_dir_, ec);
  }
}

bool HeadlessBrowser::Start(int width, int height, std::string* error) {
  const char* env = std::getenv("VIWID_CHROMIUM");
  const std::string exe = env && *env ? env : "/usr/bin/chromium";
  if (::access(exe.c_str(), X_OK) != 0) {
    *error = exe + " is not there (deploy/install-deps.sh installs Debian's chromium)";
    return false;
  }
  char tmpl[] = "/tmp/viwid-browser-XXXXXX";
  if (!::mkdtemp(tmpl)) {
    *error = "mkdtemp failed";
    return false;
  }
  profile_dir_ = tmpl;
  int in[2], out[2];  // in: test -> browser (its fd 3); out: browser (fd 4) -> test
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0) {
    *error = "pipe failed";
    return false;
  }
  const std::vector<std::string> args = {
      exe,
      "--headless",
      "--no-sandbox",
      "--disable-gpu",
      "--remote-debugging-pipe",
      "--user-data-dir=" + profile_dir_,
      "--no-first-run",
      "--no-default-browser-check",
      "--disable-extensions",
      "--disable-background-networking",
      "--disable-dev-shm-usage",
      "--disable-background-timer-throttling",
      "--disable-renderer-backgrounding",
      "--hide-scrollbars",
      "--mute-audio",
      "--window-size=" + std::to_string(width) + "," + std::to_string(height),
      "about:blank"};
  const std::string log = profile_dir_ + "/browser.log";
  // Everything allocated before fork: the child of a threaded process may
  // only make async-signal-safe calls until exec.
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_ = ::fork();
  if (pid_ < 0) {
    *error = "fork failed";
    return false;
  }
  if (pid_ == 0) {
    ::setpgid(0, 0);
    // Move both ends above 4 first: a pipe end that already is fd 3 or 4
    // would be overwritten by the other dup2, or keep its close-on-exec
    // (dup2 onto itself clears nothing).
    const int r = ::fcntl(in[0], F_DUPFD, 10);
    const int w = ::fcntl(out[1], F_DUPFD, 10);
    ::dup2(r, 3);  // dup2 clears close-on-exec on the copies
    ::dup2(w, 4);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(out[1]);
  to_browser_ = in[1];
  from_browser_ = out[0];

  const auto targets = Call("Target.getTargets", "{}", true, error, std::chrono::seconds(30));
  if (!targets) return false;
  google::protobuf::Value v;
  std::string target_id;
  if (ParseJson(*targets, &v)) {
    const auto* result = Field(v, "result");
    const auto* infos = result ? Field(*result, "targetInfos") : nullptr;
    if (infos && infos->has_list_value()) {
      for (const auto& t : infos->list_value().values()) {
        const auto* type = Field(t, "type");
        const auto* id = Field(t, "targetId");
        if (type && id && type->string_value() == "page") target_id = id->string_value();
      }
    }
  }
  if (target_id.empty()) {
    *error = "the browser has no page: " + *targets;
    return false;
  }
  const auto attached =
      Call("Target.attachToTarget", "{\"targetId\":" + JsonQuote(target_id) + ",\"flatten\":true}",
           true, error);
  if (!attached || !ParseJson(*attached, &v)) return false;
  const auto* result = Field(v, "result");
  const auto* session = result ? Field(*result, "sessionId") : nullptr;
  if (!session) {
    *error = "attach failed: " + *attached;
    return false;
  }
  session_id_ = session->string_value();
  return Call("Emulation.setDeviceMetricsOverride",
              "{\"width\":" + std::to_string(width) + ",\"height\":" + std::to_string(height) +
                  ",\"deviceScaleFactor\":1,\"mobile\":false}",
              false, error)
      .has_value();
}

bool HeadlessBrowser::Navigate(const std::string& url, std::string* error) {
  return Call("Page.navigate", "{\"url\":" + JsonQuote(url) + "}", false, error).has_value();
}

std::optional<std::string> HeadlessBrowser::Evaluate(const std::string& expression,
                                                     std::string* error) {
  const auto r = Call("Runtime.evaluate",
                      "{\"expression\":" + JsonQuote("JSON.stringify(" + expression + ")") +
                          ",\"returnByValue\":true}",
                      false, error);
  google::protobuf::Value v;
  if (!r || !ParseJson(*r, &v)) return std::nullopt;
  const auto* result = Field(v, "result");
  const auto* inner = result ? Field(*result, "result") : nullptr;
  const auto* value = inner ? Field(*inner, "value") : nullptr;
  if (!value || !value->has_string_value()) {
    *error = "evaluation failed: " + r->substr(0, 500);
    return std::nullopt;
  }
  return value->string_value();
}

std::optional<std::string> HeadlessBrowser::Text(const std::string& id) {
  std::string error;
  const auto json = Evaluate(
      "(document.getElementById(" + JsonQuote(id) + ") || {textContent: null}).textContent",
      &error);
  google::protobuf::Value v;
  if (!json || !ParseJson(*json, &v) || !v.has_string_value()) return std::nullopt;
  return v.string_value();
}

std::optional<double> HeadlessBrowser::Number(const std::string& id) {
  const auto t = Text(id);
  if (!t) return std::nullopt;
  char* end = nullptr;
  const double d = std::strtod(t->c_str(), &end);
  if (end == t->c_str()) return std::nullopt;
  return d;
}

bool HeadlessBrowser::Screenshot(const std::string& path, std::string* error) {
  const auto r = Call("Page.captureScreenshot", "{\"format\":\"png\"}", false, error);
  google::protobuf::Value v;
  if (!r || !ParseJson(*r, &v)) return false;
  const auto* result = Field(v, "result");
  const auto* data = result ? Field(*result, "data") : nullptr;
  const auto png = data ? DecodeBase64(data->string_value()) : std::nullopt;
  if (!png) {
    *error = "no screenshot: " + r->substr(0, 300);
    return false;
  }
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream f(path, std::ios::binary);
  f << *png;
  return f.good();
}

std::optional<std::string> HeadlessBrowser::Call(const std::string& method,
                                                 const std::string& params_json, bool browser_level,
                                                 std::string* error,
                                                 std::chrono::milliseconds timeout) {
  const int id = next_id_++;
  std::string msg = "{\"id\":" + std::to_string(id) + ",\"method\":" + JsonQuote(method) +
                    ",\"params\":" + params_json;
  if (!browser_level) msg += ",\"sessionId\":" + JsonQuote(session_id_);
  msg += "}";
  msg.push_back('\0');
  for (size_t sent = 0; sent < msg.size();) {
    const ssize_t n = ::write(to_browser_, msg.data() + sent, msg.size() - sent);
    if (n <= 0) {
      *error = "the browser's pipe is closed (" + method + ")";
      return std::nullopt;
    }
    sent += static_cast<size_t>(n);
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    // Complete messages end in '\0'; events (no id) are skipped.
    size_t end;
    while ((end = buffer_.find('\0')) != std::string::npos) {
      std::string m = buffer_.substr(0, end);
      buffer_.erase(0, end + 1);
      google::protobuf::Value v;
      if (!ParseJson(m, &v)) continue;
      const auto* got = Field(v, "id");
      if (!got || got->number_value() != id) continue;
      if (Field(v, "error")) {
        *error = method + " failed: " + m.substr(0, 500);
        return std::nullopt;
      }
      return m;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      *error = method + ": no answer from the browser in time";
      return std::nullopt;
    }
    pollfd p{from_browser_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    char buf[65536];
    const ssize_t n = ::read(from_browser_, buf, sizeof(buf));
    if (n <= 0) {
      *error = "the browser exited (" + method + "); log in " + profile_dir_ + "/browser.log";
      return std::nullopt;
    }
    buffer_.append(buf, static_cast<size_t>(n));
  }
}

}  // namespace viwid::tool::testing
