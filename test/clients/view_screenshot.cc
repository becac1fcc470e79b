// Not a test: a screenshot of a running `viwid view` with the browser test's
// code (docs/view.png is the demo run's: ./deploy/demo.sh --view, then
// build/test/clients/viwid_view_screenshot http://127.0.0.1:8080/ docs/view.png).
// Waits until the page has poses, then one more second for the drawing.
#include <chrono>
#include <cstdio>
#include <thread>

#include "headless_browser.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: viwid_view_screenshot URL OUT.png\n");
    return 2;
  }
  viwid::tool::testing::HeadlessBrowser browser;
  std::string error;
  if (!browser.Start(1400, 900, &error) || !browser.Navigate(argv[1], &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  for (int i = 0; i < 300 && browser.Number("poses-received").value_or(0) <= 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (browser.Number("poses-received").value_or(0) <= 0) {
    std::fprintf(stderr, "no poses on the page after 30 s\n");
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  if (!browser.Screenshot(argv[2], &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  std::printf("wrote %s\n", argv[2]);
  return 0;
}
