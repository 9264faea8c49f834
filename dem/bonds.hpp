#pragma once
// The cemented bonds of a sample and how many of them the loading has broken (how the
// samples fail). A bond is a particle-particle contact present when cementation
// ends; it is broken while its two grains no longer touch (overlap <= 0). The simplified
// JKR cohesion of LIGGGHTS acts only between touching grains and keeps no memory, so a bond
// that closes again carries its cohesion again, and counts as intact again here: the measure
// follows the model, it does not add an irreversible damage the model does not have.
//
// Bonds are keyed by particle ids (not indices), so they survive neighbour rebuilds and the
// cut of the sample; a bond one of whose grains has been deleted (cut away) is not counted
// at all, neither as initial nor as broken. Touching is decided from the positions and radii
// (the same test as the force pass), independent of the pair record's layout.
#include "core/types.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace softsand {
class Checkpoint;
}

namespace softsand::dem {

class DemSystem;

// Sorted (smaller id, larger id) pairs.
struct BondSet {
  std::vector<std::pair<Index, Index>> pairs;
  std::size_t size() const { return pairs.size(); }
};

// The particle-particle contacts touching now.
BondSet record_bonds(const DemSystem& s);

struct BondDamage {
  Index initial = 0;  // bonds whose two grains both still exist
  Index broken = 0;   // of those, the ones whose grains no longer touch
  double fraction() const { return initial > 0 ? double(broken) / double(initial) : 0.0; }
  // Per particle (index order of the system): its bonds and how many are broken.
  std::vector<std::int32_t> bonds_per_grain, broken_per_grain;
  // broken / bonds of each grain (0 for a grain without bonds).
  std::vector<double> damage_per_grain() const;
};

BondDamage bond_damage(const DemSystem& s, const BondSet& bonds);

// The bonds of `bonds` intact now (both grains present and touching): at the start of a
// loading, the set whose breaking is the loading's own damage.
BondSet intact_bonds(const DemSystem& s, const BondSet& bonds);

// Checkpoint fields `<prefix>bonds` (2 ids per bond) for restarts.
void put_bonds(Checkpoint& ck, const std::string& prefix, const BondSet& b);
BondSet get_bonds(const Checkpoint& ck, const std::string& prefix);

}  // namespace softsand::dem
