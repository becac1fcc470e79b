#include "viwid/io/version.h"

namespace viwid::io {

const char* Version() { return VIWID_VERSION_STRING; }

}  // namespace viwid::io
