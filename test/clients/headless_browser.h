// A real browser for the tests: Debian's chromium, headless, driven over the
// DevTools protocol on a pipe (--remote-debugging-pipe: JSON messages ending
// in '\0' on the browser's fds 3 and 4). No port, no websocket library, and it
// works as root (--no-sandbox). Unlike --dump-dom with a virtual-time budget,
// which waits for the network to go idle and so never ends on a page holding
// an event stream, the test can read the live DOM as often as it likes.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>

namespace viwid::tool::testing {

class HeadlessBrowser {
 public:
  HeadlessBrowser() = default;
  ~HeadlessBrowser();  // kills the browser, removes its profile directory
  HeadlessBrowser(const HeadlessBrowser&) = delete;
  HeadlessBrowser& operator=(const HeadlessBrowser&) = delete;

  // Starts chromium ($VIWID_CHROMIUM or /usr/bin/chromium) with a viewport
  // of width x height CSS pixels and opens a page. False with *error.
  bool Start(int width, int height, std::string* error);
  bool Navigate(const std::string& url, std::string* error);
  // Evaluates a JavaScript expression in the page; its value as JSON
  // (JSON.stringify), or nullopt with *error.
  std::optional<std::string> Evaluate(const std::string& expression, std::string* error);
  // document.getElementById(id).textContent, or nullopt.
  std::optional<std::string> Text(const std::string& id);
  // The same as a number (nullopt when absent or not a number).
  std::optional<double> Number(const std::string& id);
  // Writes a PNG of the viewport. False with *error.
  bool Screenshot(const std::string& path, std::string* error);

 private:
  // Sends a command (to the page's session unless `browser_level`) and
  // returns the whole response message, or nullopt (timeout or error).
  std::optional<std::string> Call(const std::string& method, const std::string& params_json,
                                  bool browser_level, std::string* error,
                                  std::chrono::milliseconds timeout = std::chrono::seconds(20));

  pid_t pid_ = -1;
  int to_browser_ = -1;
  int from_browser_ = -1;
  std::string profile_dir_;
  std::string session_id_;
  std::string buffer_;
  int next_id_ = 1;
};

// base64 (the screenshot's encoding) to bytes; nullopt on a bad character.
std::optional<std::string> DecodeBase64(const std::string& text);

}  // namespace viwid::tool::testing
