#include "core/checkpoint.hpp"

#include "core/error.hpp"
#include "core/fileio.hpp"

#include <hdf5.h>

#include <fcntl.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace softsand {

bool Checkpoint::has(const std::string& name) const {
  return reals_.count(name) || sources_.count(name) || deferred_.count(name) || ints_.count(name) ||
         texts_.count(name);
}

void Checkpoint::put_source(const std::string& name, std::size_t size, RealSource fill) {
  reals_.erase(name);
  deferred_.erase(name);
  sources_[name] = {size, std::move(fill)};
}

const std::vector<double>& Checkpoint::reals(const std::string& name) const {
  auto it = reals_.find(name);
  if (it != reals_.end()) return it->second;
  if (!sources_.count(name) && !deferred_.count(name))
    throw IoError("checkpoint " + source_ + " has no entry '" + name + "'");
  std::vector<double> all(real_size(name));
  read_reals(name, [&](std::size_t begin, std::span<const double> v) {
    std::copy(v.begin(), v.end(), all.begin() + std::ptrdiff_t(begin));
  });
  std::vector<double>& stored = reals_[name];  // before the erase: name may be the deferred key
  stored = std::move(all);
  deferred_.erase(name);
  return stored;
}

std::size_t Checkpoint::real_size(const std::string& name) const {
  if (auto it = reals_.find(name); it != reals_.end()) return it->second.size();
  if (auto it = sources_.find(name); it != sources_.end()) return it->second.size;
  if (auto it = deferred_.find(name); it != deferred_.end()) return it->second;
  throw IoError("checkpoint " + source_ + " has no entry '" + name + "'");
}

void Checkpoint::materialize() const {
  for (const auto& [name, src] : sources_) (void)reals(name);
  while (!deferred_.empty()) (void)reals(std::string(deferred_.begin()->first));
}

bool Checkpoint::operator==(const Checkpoint& o) const {
  materialize();
  o.materialize();
  return reals_ == o.reals_ && ints_ == o.ints_ && texts_ == o.texts_;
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

// A real array written slab by slab from its source (never whole in memory).
void write_source(hid_t group, const std::string& name, std::size_t size, const Checkpoint::RealSource& fill) {
  const hsize_t n = size;
  hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t link_props = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(link_props, 1);
  hid_t set = H5Dcreate2(group, name.c_str(), H5T_NATIVE_DOUBLE, space, link_props, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(link_props);
  herr_t st = set >= 0 ? 0 : -1;
  std::vector<double> buf(std::min(size, Checkpoint::slab_values));
  for (std::size_t begin = 0; st >= 0 && begin < size; begin += buf.size()) {
    const std::size_t m = std::min(buf.size(), size - begin);
    fill(begin, std::span<double>(buf.data(), m));
    const hsize_t start = begin, count = m;
    hid_t mem = H5Screate_simple(1, &count, nullptr);
    st = H5Sselect_hyperslab(space, H5S_SELECT_SET, &start, nullptr, &count, nullptr);
    if (st >= 0) st = H5Dwrite(set, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, buf.data());
    H5Sclose(mem);
  }
  if (set >= 0) H5Dclose(set);
  H5Sclose(space);
  if (st < 0) throw IoError("HDF5 could not write dataset '" + name + "'");
}

// Reading a damaged file: every failure is "truncated or corrupt" (bad input, exit 2).
[[noreturn]] void corrupt(const std::string& file, const std::string& what) {
  throw InputError("checkpoint " + file + " is truncated or corrupt (" + what + ")");
}

// Values of a dataset, bounded as read_dataset's.
std::size_t dataset_size(hid_t group, const std::string& name, std::size_t value_bytes, const std::string& file,
                         std::uintmax_t max_bytes) {
  hid_t set = H5Dopen2(group, name.c_str(), H5P_DEFAULT);
  if (set < 0) corrupt(file, "cannot open dataset '" + name + "'");
  hid_t space = H5Dget_space(set);
  const hssize_t n = space < 0 ? -1 : H5Sget_simple_extent_npoints(space);
  if (space >= 0) H5Sclose(space);
  H5Dclose(set);
  if (n < 0 || static_cast<std::uintmax_t>(n) > max_bytes / value_bytes)
    corrupt(file, "dataset '" + name + "' has an impossible size");
  return std::size_t(n);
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
  // HDF5 writes the file under its temporary name (the sec2 driver: the data go from the
  // owners' slabs to the file, no image of the file in memory). A full disk must never
  // fail inside HDF5 (a file left open with unflushed data, flushed again by its exit
  // handler, crashed there): the file's blocks are reserved first (posix_fallocate, which
  // fails at once on a full disk or a file-size limit), and HDF5 then writes only into
  // reserved space. The file is cut back to HDF5's end of file, its CRC-64 appended, and it
  // is renamed onto the final name.
  std::uintmax_t bound = std::uintmax_t(4) << 20;
  std::size_t datasets = reals_.size() + sources_.size() + ints_.size() + texts_.size();
  for (const auto& [k, v] : reals_) bound += v.size() * sizeof(double);
  for (const auto& [k, v] : sources_) bound += v.size * sizeof(double);
  for (const auto& [k, v] : ints_) bound += v.size() * sizeof(std::int64_t);
  for (const auto& [k, v] : texts_) bound += v.size();
  bound += datasets * 8192;  // object headers, links, groups: well under this each
  const std::filesystem::path tmp = temporary_name(path);
  const auto fail = [&](const std::string& why) -> IoError {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return IoError("cannot write " + path.string() + ": " + why);
  };
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_sec2(fapl);
  hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  if (file < 0) {
    H5Pclose(fapl);
    throw fail("HDF5 cannot create it");
  }
  hsize_t image_size = 0;
  try {
    void* handle = nullptr;
    if (H5Fget_vfd_handle(file, fapl, &handle) < 0 || handle == nullptr) throw fail("HDF5 gave no file handle");
    if (const int e = posix_fallocate(*static_cast<int*>(handle), 0, off_t(bound)); e != 0)
      throw fail(std::string(std::strerror(e)) + " (disk full?)");
    hid_t g = H5Gcreate2(file, "real", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (const auto& [k, v] : reals_) write_dataset(g, k, H5T_NATIVE_DOUBLE, v.data(), v.size());
    for (const auto& [k, v] : sources_)
      if (!reals_.count(k)) write_source(g, k, v.size, v.fill);
    H5Gclose(g);
    g = H5Gcreate2(file, "int", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (const auto& [k, v] : ints_) write_dataset(g, k, H5T_NATIVE_INT64, v.data(), v.size());
    H5Gclose(g);
    g = H5Gcreate2(file, "text", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (const auto& [k, v] : texts_) write_dataset(g, k, H5T_NATIVE_CHAR, v.data(), v.size());
    H5Gclose(g);
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0 || H5Fget_filesize(file, &image_size) < 0)
      throw fail("HDF5 could not finish it");
  } catch (...) {
    H5Pclose(fapl);
    H5Fclose(file);
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  H5Pclose(fapl);
  if (H5Fclose(file) < 0) throw fail("HDF5 could not close it");
  std::error_code ec;
  std::filesystem::resize_file(tmp, image_size, ec);  // the reserve past HDF5's end
  if (ec) throw fail(ec.message());
  {  // HDF5 refuses a file shorter than its superblock's end of file: the cut kept it all
    hid_t again = H5Fopen(tmp.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (again < 0) throw fail("internal error: HDF5 cannot open the file it wrote");
    H5Fclose(again);
  }
  std::FILE* f = std::fopen(tmp.c_str(), "r+b");
  if (!f) throw fail(std::strerror(errno));
  Crc64 crc;
  std::vector<char> buf(std::size_t(1) << 20);
  bool ok = true;
  for (std::uintmax_t done = 0; ok && done < image_size;) {
    const std::size_t n = std::size_t(std::min<std::uintmax_t>(buf.size(), image_size - done));
    ok = std::fread(buf.data(), 1, n, f) == n;
    crc.add(buf.data(), n);
    done += n;
  }
  std::uint64_t sum = crc.value();
  char trailer[kTrailerSize];
  std::memcpy(trailer, kTrailerMagic, sizeof kTrailerMagic);
  for (int b = 0; b < 8; ++b, sum >>= 8) trailer[8 + b] = static_cast<char>(sum & 0xffu);
  ok = ok && std::fseek(f, 0, SEEK_END) == 0 && std::fwrite(trailer, 1, kTrailerSize, f) == kTrailerSize;
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) throw fail(std::string(std::strerror(err)) + " (disk full?)");
  commit_file(tmp, path);  // IoError naming both; the temporary is removed
}

void Checkpoint::read_reals(const std::string& name,
                            const std::function<void(std::size_t begin, std::span<const double> values)>& sink) const {
  if (auto it = reals_.find(name); it != reals_.end()) {
    sink(0, it->second);
    return;
  }
  if (auto it = sources_.find(name); it != sources_.end()) {
    std::vector<double> buf(std::min(it->second.size, slab_values));
    for (std::size_t begin = 0; begin < it->second.size; begin += buf.size()) {
      const std::size_t m = std::min(buf.size(), it->second.size - begin);
      it->second.fill(begin, std::span<double>(buf.data(), m));
      sink(begin, std::span<const double>(buf.data(), m));
    }
    return;
  }
  const auto d = deferred_.find(name);
  if (d == deferred_.end()) throw IoError("checkpoint " + source_ + " has no entry '" + name + "'");
  // The file is read again (its CRC was verified by load(); a restart reads at once).
  SilenceHdf5 quiet;
  hid_t file = H5Fopen(source_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) corrupt(source_, "HDF5 cannot open it again");
  hid_t set = H5Dopen2(file, ("real/" + name).c_str(), H5P_DEFAULT);
  hid_t space = set < 0 ? -1 : H5Dget_space(set);
  bool ok = space >= 0 && H5Sget_simple_extent_npoints(space) == hssize_t(d->second);
  std::vector<double> buf(std::min(d->second, slab_values));
  try {
    for (std::size_t begin = 0; ok && begin < d->second; begin += buf.size()) {
      const std::size_t m = std::min(buf.size(), d->second - begin);
      const hsize_t start = begin, count = m;
      hid_t mem = H5Screate_simple(1, &count, nullptr);
      ok = H5Sselect_hyperslab(space, H5S_SELECT_SET, &start, nullptr, &count, nullptr) >= 0 &&
           H5Dread(set, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, buf.data()) >= 0;
      H5Sclose(mem);
      if (ok) sink(begin, std::span<const double>(buf.data(), m));
    }
  } catch (...) {
    if (space >= 0) H5Sclose(space);
    if (set >= 0) H5Dclose(set);
    H5Fclose(file);
    throw;
  }
  if (space >= 0) H5Sclose(space);
  if (set >= 0) H5Dclose(set);
  H5Fclose(file);
  if (!ok) corrupt(source_, "cannot read dataset '" + name + "' again");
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
          if (std::string(gname) == "real") {
            if (const std::size_t n = dataset_size(g, k, sizeof(double), name, file_size); n > deferred_values)
              c.deferred_[k] = n;  // read on demand (read_reals), slab by slab
            else
              c.reals_[k] = read_dataset<double>(g, k, H5T_NATIVE_DOUBLE, name, file_size);
          }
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
