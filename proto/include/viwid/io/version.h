// The project's version, shared by the daemon, the tools and the status message.
#pragma once

namespace viwid::io {

// "MAJOR.MINOR.PATCH" of this build (from the top-level CMake project()).
const char* Version();

}  // namespace viwid::io
