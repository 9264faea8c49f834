#pragma once
// Checkpoints: a flat bag of named arrays and scalars, saved to and loaded from HDF5.
// Modules put their complete state in (as doubles and 64-bit integers, bit for bit) and
// get it back on --restart. Saving goes through a temporary name and a rename; a CRC-64 of
// the file follows the HDF5 image and is verified before loading (a damaged or truncated
// file is refused with InputError, "truncated or corrupt").
//
// Large arrays (a lattice's populations) are never copied whole: on saving, put_source
// hands over a function that fills slabs of the array from its owner, and HDF5 writes them
// straight into the file; on loading, arrays above deferred_values stay in the file until
// read_reals delivers them slab by slab (reals() still gives the whole array, read then).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <span>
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
  // fill(begin, out) writes values [begin, begin + out.size()) of a real array of `size`
  // values; called while save() runs (the owner must outlive it), slab after slab in order.
  using RealSource = std::function<void(std::size_t begin, std::span<double> out)>;
  void put_source(const std::string& name, std::size_t size, RealSource fill);
  // Values per slab of put_source and read_reals (8 MiB of doubles).
  static constexpr std::size_t slab_values = std::size_t(1) << 20;
  // Real arrays of more values than this are read on demand after load().
  static constexpr std::size_t deferred_values = std::size_t(4) << 20;

  bool has(const std::string& name) const;
  // Throws IoError naming the checkpoint and the missing entry.
  const std::vector<double>& reals(const std::string& name) const;
  const std::vector<std::int64_t>& ints(const std::string& name) const;
  const std::string& text(const std::string& name) const;
  // Values of a real array (stored, put_source's or deferred), without reading it.
  std::size_t real_size(const std::string& name) const;
  // Hands the real array `name` to sink slab by slab, in order (one call for an array in
  // memory). A deferred array that can no longer be read is "truncated or corrupt".
  void read_reals(const std::string& name,
                  const std::function<void(std::size_t begin, std::span<const double> values)>& sink) const;
  double scalar(const std::string& name) const { return reals(name).at(0); }
  std::int64_t scalar_int(const std::string& name) const { return ints(name).at(0); }

  void save(const std::filesystem::path& path) const;
  static Checkpoint load(const std::filesystem::path& path);

  // Compares the values (deferred arrays are read; sources are filled).
  bool operator==(const Checkpoint& o) const;

 private:
  struct Source {
    std::size_t size;
    RealSource fill;
  };
  void materialize() const;  // sources and deferred arrays into reals_
  // mutable: reals() of a deferred array reads it into reals_ on first use.
  mutable std::map<std::string, std::vector<double>> reals_;
  std::map<std::string, Source> sources_;
  mutable std::map<std::string, std::size_t> deferred_;  // name -> values, still in source_
  std::map<std::string, std::vector<std::int64_t>> ints_;
  std::map<std::string, std::string> texts_;
  std::string source_;  // file it was loaded from, for messages
};

}  // namespace softsand
