// .npz archives through libzip: every "<key>.npy" member parsed by ParseNpy.
#include <zip.h>

#include <memory>

#include "viwid/tool/errors.h"
#include "viwid/tool/npy.h"

namespace viwid::tool {
namespace {

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }  // read-only: nothing to write back
};
struct ZipFileCloser {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};

}  // namespace

std::map<std::string, NpyArray> ReadNpz(const std::string& path, uint64_t max_member_bytes) {
  int err = 0;
  std::unique_ptr<zip_t, ZipCloser> zip(zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &err));
  if (!zip) {
    zip_error_t ze;
    zip_error_init_with_code(&ze, err);
    const std::string why = zip_error_strerror(&ze);
    zip_error_fini(&ze);
    throw InputError("cannot open '" + path + "' as an .npz (zip) archive: " + why);
  }
  std::map<std::string, NpyArray> out;
  const zip_int64_t n = zip_get_num_entries(zip.get(), 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(zip.get(), static_cast<zip_uint64_t>(i), 0, &st) != 0 ||
        !(st.valid & ZIP_STAT_NAME) || !(st.valid & ZIP_STAT_SIZE)) {
      throw InputError(path + ": unreadable archive entry " + std::to_string(i));
    }
    const std::string member = st.name;
    if (member.size() < 5 || member.compare(member.size() - 4, 4, ".npy") != 0) continue;
    const std::string where = path + "[" + member + "]";
    if (st.size > max_member_bytes) {
      throw InputError(where + ": member of " + std::to_string(st.size) + " bytes is too large");
    }
    std::unique_ptr<zip_file_t, ZipFileCloser> f(
        zip_fopen_index(zip.get(), static_cast<zip_uint64_t>(i), 0));
    if (!f) throw InputError(where + ": cannot open: " + zip_strerror(zip.get()));
    std::string bytes(static_cast<size_t>(st.size), '\0');
    zip_uint64_t got = 0;
    while (got < st.size) {
      const zip_int64_t r = zip_fread(f.get(), bytes.data() + got, st.size - got);
      if (r < 0) throw InputError(where + ": read error: " + zip_file_strerror(f.get()));
      if (r == 0) break;
      got += static_cast<zip_uint64_t>(r);
    }
    if (got != st.size) throw InputError(where + ": truncated member");
    out[member.substr(0, member.size() - 4)] = ParseNpy(bytes, where);
  }
  return out;
}

}  // namespace viwid::tool
