#include "dem/bonds.hpp"

#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "dem/dem_system.hpp"

#include <algorithm>
#include <iterator>
#include <string>
#include <unordered_map>

namespace softsand::dem {

namespace {

// Calls f(i, j) for every touching pair (i owner, j partner; particle indices), in the
// pair list's order.
template <class F>
void for_each_touching_pair(const DemSystem& s, F&& f) {
  const ParticleStore& p = s.particles();
  const PairList& L = s.pairs();
  if (L.start.size() != p.size() + 1) return;  // no neighbour list yet
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::int32_t k = L.start[i]; k < L.start[i + 1]; ++k) {
      const std::size_t q = static_cast<std::size_t>(k);
      const std::size_t j = static_cast<std::size_t>(L.j[q]);
      const Real reach = p.radius[i] + p.radius[j];
      if (s.pair_vector(i, q).squaredNorm() < reach * reach) f(i, j);
    }
}

std::pair<Index, Index> key(Index a, Index b) { return a < b ? std::pair{a, b} : std::pair{b, a}; }

}  // namespace

BondSet record_bonds(const DemSystem& s) {
  const ParticleStore& p = s.particles();
  BondSet b;
  for_each_touching_pair(s, [&](std::size_t i, std::size_t j) { b.pairs.push_back(key(p.id[i], p.id[j])); });
  std::sort(b.pairs.begin(), b.pairs.end());
  b.pairs.erase(std::unique(b.pairs.begin(), b.pairs.end()), b.pairs.end());
  return b;
}

BondDamage bond_damage(const DemSystem& s, const BondSet& bonds) {
  const ParticleStore& p = s.particles();
  std::unordered_map<Index, std::size_t> index_of;
  index_of.reserve(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) index_of.emplace(p.id[i], i);
  std::vector<std::pair<Index, Index>> touching;
  for_each_touching_pair(s, [&](std::size_t i, std::size_t j) { touching.push_back(key(p.id[i], p.id[j])); });
  std::sort(touching.begin(), touching.end());
  BondDamage d;
  d.bonds_per_grain.assign(p.size(), 0);
  d.broken_per_grain.assign(p.size(), 0);
  for (const auto& [a, b] : bonds.pairs) {
    const auto ia = index_of.find(a), ib = index_of.find(b);
    if (ia == index_of.end() || ib == index_of.end()) continue;  // a grain was cut away
    ++d.initial;
    ++d.bonds_per_grain[ia->second], ++d.bonds_per_grain[ib->second];
    if (!std::binary_search(touching.begin(), touching.end(), std::pair{a, b})) {
      ++d.broken;
      ++d.broken_per_grain[ia->second], ++d.broken_per_grain[ib->second];
    }
  }
  return d;
}

BondSet intact_bonds(const DemSystem& s, const BondSet& bonds) {
  const BondSet touching = record_bonds(s);  // sorted, and only pairs of existing grains
  BondSet out;
  std::set_intersection(bonds.pairs.begin(), bonds.pairs.end(), touching.pairs.begin(), touching.pairs.end(),
                        std::back_inserter(out.pairs));
  return out;
}

std::vector<double> BondDamage::damage_per_grain() const {
  std::vector<double> out(bonds_per_grain.size(), 0.0);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (bonds_per_grain[i] > 0) out[i] = double(broken_per_grain[i]) / double(bonds_per_grain[i]);
  return out;
}

void put_bonds(Checkpoint& ck, const std::string& prefix, const BondSet& b) {
  std::vector<std::int64_t> ids;
  ids.reserve(2 * b.size());
  for (const auto& [x, y] : b.pairs) ids.push_back(x), ids.push_back(y);
  ck.put(prefix + "bonds", std::move(ids));
}

BondSet get_bonds(const Checkpoint& ck, const std::string& prefix) {
  const std::vector<std::int64_t>& ids = ck.ints(prefix + "bonds");
  if (ids.size() % 2 != 0) throw InputError("checkpoint: " + prefix + "bonds holds an odd number of ids");
  BondSet b;
  for (std::size_t k = 0; k < ids.size(); k += 2) b.pairs.emplace_back(Index(ids[k]), Index(ids[k + 1]));
  if (!std::is_sorted(b.pairs.begin(), b.pairs.end()))
    throw InputError("checkpoint: " + prefix + "bonds is not sorted (not written by softsand)");
  return b;
}

}  // namespace softsand::dem
