// The files of `viwid view`'s page (clients/tool/view/: index.html, view.js,
// view.css), read once at start and served from memory.
#pragma once

#include <string>
#include <vector>

namespace viwid::tool {

struct ViewPageFile {
  std::string path;  // URL path: "/", "/view.js", "/view.css"
  std::string content_type;
  std::string body;
};

// Where the page's files are: `dir` if not empty; else the installed copy,
// <prefix>/share/viwid/view next to the running executable's
// <prefix>/bin; else the source tree's (a build-tree binary). Throws
// std::runtime_error naming the places looked at when none has index.html.
std::string FindViewPageDir(const std::string& dir);
std::vector<ViewPageFile> LoadViewPage(const std::string& dir);

}  // namespace viwid::tool
