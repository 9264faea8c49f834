#include "core/checkpoint.hpp"

#include "core/error.hpp"
#include "core/fileio.hpp"

#include <hdf5.h>

#include <array>
#include <cstring>
#include <fstream>

namespace softsand {

bool Checkpoint::has(const std::string& name) const {
  return reals_.count(name) || ints_.count(name) || texts_.count(name);
}

const std::vector<double>& Checkpoint::reals(const std::string& name) const {
  auto it = reals_.find(name);
  if (it == reals_.end()) throw IoError("checkpoint " + source_ + " has no entry '" + name + "'");
  return it->second;
}
const std::vector<std::int64_t>& Checkpoint::ints(const std::string& name) const {
  auto it = ints_.find(name);
  if (it == ints_.end()) throw IoError("checkpoint " + source_ + " has no entry '" + name + "'");
  return it->second;
}
const std::string& Checkpoint::text(const std::string& name) const {
  auto it = texts_.find(name);
  if (it == texts_.end()) throw IoError("checkpoint " + source_ + " has no entry '" + name + "'");
  return it->second;
}

namespace {

// Datasets live in three groups so that a name's type is known on loading.
void write_dataset(hid_t group, const std::string& name, hid_t type, const void* data, hsize_t n) {
  hid_t space = H5Screate_simple(1, &n, nullptr);
  // Names may contain '/' ("dem/x"): create the intermediate groups.
  hid_t link_props = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(link_props, 1);
  hid_t set = H5Dcreate2(group, name.c_str(), type, space, link_props, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(link_props);
  herr_t st = set >= 0 ? H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : -1;
  if (set >= 0) H5Dclose(set);
  H5Sclose(space);
  if (st < 0) throw IoError("HDF5 could not write dataset '" + name + "'");
}

// Reading a damaged file: every failure is "truncated or corrupt" (bad input, exit 2).
[[noreturn]] void corrupt(const std::string& file, const std::string& what) {
  throw InputError("checkpoint " + file + " is truncated or corrupt (" + what + ")");
}

// `max_bytes` bounds what a dataset can hold (the file size: the data are not compressed),
// so that a damaged size never allocates more than the file.
template <class T>
std::vector<T> read_dataset(hid_t group, const std::string& name, hid_t type, const std::string& file,
                            std::uintmax_t max_bytes) {
  hid_t set = H5Dopen2(group, name.c_str(), H5P_DEFAULT);
  if (set < 0) corrupt(file, "cannot open dataset '" + name + "'");
  hid_t space = H5Dget_space(set);
  const hssize_t n = space < 0 ? -1 : H5Sget_simple_extent_npoints(space);
  if (n < 0 || static_cast<std::uintmax_t>(n) > max_bytes / sizeof(T)) {
    if (space >= 0) H5Sclose(space);
    H5Dclose(set);
    corrupt(file, "dataset '" + name + "' has an impossible size");
  }
  std::vector<T> v(static_cast<std::size_t>(n));
  herr_t st = n > 0 ? H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) : 0;
  H5Sclose(space);
  H5Dclose(set);
  if (st < 0) corrupt(file, "cannot read dataset '" + name + "'");
  return v;
}

// CRC-64 (ECMA-182 polynomial, reflected).
class Crc64 {
 public:
  void add(const void* data, std::size_t n) {
    static const std::array<std::uint64_t, 256> table = [] {
      std::array<std::uint64_t, 256> t{};
      for (std::uint64_t i = 0; i < 256; ++i) {
        std::uint64_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0xC96C5795D7870F42ULL : c >> 1;
        t[i] = c;
      }
      return t;
    }();
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) crc_ = table[(crc_ ^ p[i]) & 0xffu] ^ (crc_ >> 8);
  }
  std::uint64_t value() const { return ~crc_; }

 private:
  std::uint64_t crc_ = ~0ULL;
};

// The file is the HDF5 image followed by a trailer: kTrailerMagic and the CRC-64 of the
// image (8 bytes, little endian). load() verifies it before HDF5 parses a byte, so a damaged
// file is refused (never parsed, never a silently different run); HDF5 ignores bytes past
// the end of its image, so the file stays readable by any HDF5 tool.
constexpr char kTrailerMagic[8] = {'s', 'o', 'f', 't', 's', 'a', 'n', 'd'};
constexpr std::size_t kTrailerSize = 16;

// Paths of all datasets below a group, recursively ("dem/x").
herr_t collect_dataset(hid_t group, const char* name, const H5O_info_t* info, void* out) {
  (void)group;
  if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}
std::vector<std::string> member_names(hid_t group) {
  std::vector<std::string> names;
  H5Ovisit2(group, H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &names, H5O_INFO_BASIC);
  return names;
}

struct SilenceHdf5 {
  H5E_auto2_t func;
  void* data;
  SilenceHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~SilenceHdf5() { H5Eset_auto2(H5E_DEFAULT, func, data); }
};

}  // namespace

void Checkpoint::save(const std::filesystem::path& path) const {
  SilenceHdf5 quiet;
  // The file is built in memory (HDF5's core driver, no backing store) and written with
  // write_file_atomic: a full disk is then an ordinary write error (the temporary file is
  // removed, IoError), never an HDF5 file left open with unflushed data that its exit
  // handler would try to flush again (it crashed there).
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, std::size_t(16) << 20, 0);
  hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file < 0) throw IoError("cannot create checkpoint " + path.string() + " in memory");
  std::string image;
  try {
    hid_t g = H5Gcreate2(file, "real", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (const auto& [k, v] : reals_) write_dataset(g, k, H5T_NATIVE_DOUBLE, v.data(), v.size());
    H5Gclose(g);
    g = H5Gcreate2(file, "int", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (const auto& [k, v] : ints_) write_dataset(g, k, H5T_NATIVE_INT64, v.data(), v.size());
    H5Gclose(g);
    g = H5Gcreate2(file, "text", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (const auto& [k, v] : texts_) write_dataset(g, k, H5T_NATIVE_CHAR, v.data(), v.size());
    H5Gclose(g);
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) throw IoError("HDF5 could not finish checkpoint " + path.string());
    const ssize_t size = H5Fget_file_image(file, nullptr, 0);
    if (size <= 0) throw IoError("HDF5 gave no image of checkpoint " + path.string());
    image.resize(static_cast<std::size_t>(size));
    if (H5Fget_file_image(file, image.data(), image.size()) != size)
      throw IoError("HDF5 gave a short image of checkpoint " + path.string());
  } catch (...) {
    H5Fclose(file);
    throw;
  }
  H5Fclose(file);
  Crc64 crc;
  crc.add(image.data(), image.size());
  std::uint64_t sum = crc.value();
  image.append(kTrailerMagic, sizeof kTrailerMagic);
  for (int b = 0; b < 8; ++b, sum >>= 8) image.push_back(static_cast<char>(sum & 0xffu));
  write_file_atomic(path, image);  // IoError naming the file on a full disk; no temporary left
}

Checkpoint Checkpoint::load(const std::filesystem::path& path) {
  SilenceHdf5 quiet;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError("checkpoint " + path.string() + " does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError("checkpoint " + path.string() + " is not a file");
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  const std::string name = path.string();
  {
    static const char signature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
    std::ifstream in(path, std::ios::binary);
    char head[8] = {};
    if (!in.read(head, sizeof head) || std::memcmp(head, signature, sizeof head) != 0)
      throw InputError(name + " is not a softsand checkpoint (not an HDF5 file)");
    if (file_size < kTrailerSize + sizeof head) corrupt(name, "too short");
    const std::uintmax_t image_size = file_size - kTrailerSize;
    Crc64 crc;
    crc.add(head, sizeof head);
    std::vector<char> buf(std::size_t(1) << 20);
    for (std::uintmax_t done = sizeof head; done < image_size;) {
      const auto n = static_cast<std::streamsize>(std::min<std::uintmax_t>(buf.size(), image_size - done));
      if (!in.read(buf.data(), n)) corrupt(name, "cannot read it");
      crc.add(buf.data(), static_cast<std::size_t>(n));
      done += static_cast<std::uintmax_t>(n);
    }
    unsigned char trailer[kTrailerSize] = {};
    if (!in.read(reinterpret_cast<char*>(trailer), kTrailerSize)) corrupt(name, "cannot read it");
    if (std::memcmp(trailer, kTrailerMagic, sizeof kTrailerMagic) != 0)
      corrupt(name, "no softsand checksum at its end: cut short, or written by an older softsand");
    std::uint64_t stored = 0;
    for (int b = 7; b >= 0; --b) stored = (stored << 8) | trailer[8 + b];
    if (stored != crc.value()) corrupt(name, "its checksum does not match its content");
  }
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) corrupt(name, "HDF5 cannot open it");
  Checkpoint c;
  c.source_ = name;
  try {
    for (const char* gname : {"real", "int", "text"}) {
      hid_t g = H5Gopen2(file, gname, H5P_DEFAULT);
      if (g < 0) throw InputError(name + " is not a softsand checkpoint (no group '" + gname + "')");
      try {
        for (const std::string& k : member_names(g)) {
          if (std::string(gname) == "real") c.reals_[k] = read_dataset<double>(g, k, H5T_NATIVE_DOUBLE, name, file_size);
          else if (std::string(gname) == "int")
            c.ints_[k] = read_dataset<std::int64_t>(g, k, H5T_NATIVE_INT64, name, file_size);
          else {
            auto chars = read_dataset<char>(g, k, H5T_NATIVE_CHAR, name, file_size);
            c.texts_[k] = std::string(chars.begin(), chars.end());
          }
        }
      } catch (...) {
        H5Gclose(g);
        throw;
      }
      H5Gclose(g);
    }
  } catch (...) {
    H5Fclose(file);
    throw;
  }
  H5Fclose(file);
  return c;
}

}  // namespace softsand
