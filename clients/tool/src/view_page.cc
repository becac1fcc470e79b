#include "viwid/tool/view_page.h"

#include <unistd.h>

#include <climits>
#include <fstream>
#include <stdexcept>

#include "viwid/tool/text.h"

namespace viwid::tool {

namespace {

bool HasIndex(const std::string& dir) { return std::ifstream(dir + "/index.html").good(); }

// The directory of the running executable, from /proc/self/exe.
std::string ExecutableDir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "";
  std::string path(buf, static_cast<size_t>(n));
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? "" : path.substr(0, slash);
}

}  // namespace

std::string FindViewPageDir(const std::string& dir) {
  if (!dir.empty()) {
    if (!HasIndex(dir)) throw std::runtime_error("no index.html in --page-dir " + dir);
    return dir;
  }
  const std::string installed = ExecutableDir() + "/../share/viwid/view";
  if (HasIndex(installed)) return installed;
  if (HasIndex(VIWID_VIEW_SOURCE_DIR)) return VIWID_VIEW_SOURCE_DIR;
  throw std::runtime_error("the view's page is neither installed at " + installed +
                           " nor in the source tree at " VIWID_VIEW_SOURCE_DIR
                           " (give --page-dir)");
}

std::vector<ViewPageFile> LoadViewPage(const std::string& dir) {
  const std::string d = FindViewPageDir(dir);
  return {
      {"/", "text/html; charset=utf-8", ReadFileText(d + "/index.html")},
      {"/view.js", "text/javascript; charset=utf-8", ReadFileText(d + "/view.js")},
      {"/view.css", "text/css; charset=utf-8", ReadFileText(d + "/view.css")},
  };
}

}  // namespace viwid::tool
