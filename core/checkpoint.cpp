#include "core/checkpoint.hpp"

#include "core/error.hpp"
#include "core/fileio.hpp"

#include <hdf5.h>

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

template <class T>
std::vector<T> read_dataset(hid_t group, const std::string& name, hid_t type) {
  hid_t set = H5Dopen2(group, name.c_str(), H5P_DEFAULT);
  if (set < 0) throw IoError("HDF5 could not open dataset '" + name + "'");
  hid_t space = H5Dget_space(set);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<T> v(static_cast<std::size_t>(n));
  herr_t st = n > 0 ? H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) : 0;
  H5Sclose(space);
  H5Dclose(set);
  if (st < 0) throw IoError("HDF5 could not read dataset '" + name + "'");
  return v;
}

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
  const auto tmp = temporary_name(path);
  hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw IoError("cannot create checkpoint " + path.string());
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
  } catch (...) {
    H5Fclose(file);
    std::filesystem::remove(tmp);
    throw;
  }
  if (H5Fclose(file) < 0) throw IoError("cannot finish checkpoint " + path.string() + " (disk full?)");
  commit_file(tmp, path);
}

Checkpoint Checkpoint::load(const std::filesystem::path& path) {
  SilenceHdf5 quiet;
  if (!std::filesystem::exists(path)) throw InputError("checkpoint " + path.string() + " does not exist");
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw InputError(path.string() + " is not a softsand checkpoint (not an HDF5 file)");
  Checkpoint c;
  c.source_ = path.string();
  try {
    for (const char* gname : {"real", "int", "text"}) {
      hid_t g = H5Gopen2(file, gname, H5P_DEFAULT);
      if (g < 0) throw InputError(path.string() + " is not a softsand checkpoint (no group '" + gname + "')");
      for (const std::string& k : member_names(g)) {
        if (std::string(gname) == "real") c.reals_[k] = read_dataset<double>(g, k, H5T_NATIVE_DOUBLE);
        else if (std::string(gname) == "int") c.ints_[k] = read_dataset<std::int64_t>(g, k, H5T_NATIVE_INT64);
        else {
          auto chars = read_dataset<char>(g, k, H5T_NATIVE_CHAR);
          c.texts_[k] = std::string(chars.begin(), chars.end());
        }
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
