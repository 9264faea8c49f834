#pragma once
// Checkpoints: a flat bag of named arrays and scalars, saved to and loaded from HDF5.
// Modules put their complete state in (as doubles and 64-bit integers, bit for bit) and
// get it back on --restart. Saving goes through a temporary name and a rename; a CRC-64 of
// the file follows the HDF5 image and is verified before loading (a damaged or truncated
// file is refused with InputError, "truncated or corrupt").
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace softsand {

class Checkpoint {
 public:
  void put(const std::string& name, std::vector<double> values) { reals_[name] = std::move(values); }
  void put(const std::string& name, std::vector<std::int64_t> values) { ints_[name] = std::move(values); }
  void put_text(const std::string& name, std::string value) { texts_[name] = std::move(value); }
  void put_scalar(const std::string& name, double v) { put(name, std::vector<double>{v}); }
  void put_scalar_int(const std::string& name, std::int64_t v) { put(name, std::vector<std::int64_t>{v}); }

  bool has(const std::string& name) const;
  // Throws IoError naming the checkpoint and the missing entry.
  const std::vector<double>& reals(const std::string& name) const;
  const std::vector<std::int64_t>& ints(const std::string& name) const;
  const std::string& text(const std::string& name) const;
  double scalar(const std::string& name) const { return reals(name).at(0); }
  std::int64_t scalar_int(const std::string& name) const { return ints(name).at(0); }

  void save(const std::filesystem::path& path) const;
  static Checkpoint load(const std::filesystem::path& path);

  bool operator==(const Checkpoint& o) const { return reals_ == o.reals_ && ints_ == o.ints_ && texts_ == o.texts_; }

 private:
  std::map<std::string, std::vector<double>> reals_;
  std::map<std::string, std::vector<std::int64_t>> ints_;
  std::map<std::string, std::string> texts_;
  std::string source_;  // file it was loaded from, for messages
};

}  // namespace softsand
