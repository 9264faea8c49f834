#pragma once
// Strict reading of YAML case files into typed structs.
//
// A ConfigNode is a view of one YAML mapping plus where it came from (file, key path).
// Every read names the key, its expected type or dimension, its default (if optional),
// its valid range and a one-line description. Reads:
//   - refuse a wrong type, a wrong unit or a value out of range with file:line:column,
//     the key path and what was expected;
//   - record the resolved value (defaults filled in) into the resolved-case tree that
//     every run writes back out;
//   - register the key in the key reference (docs/case_reference.md is generated from it).
// finish() refuses keys that were never read, naming the nearest valid key.
#include "core/units.hpp"

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace YAML {
class Node;
}

namespace softsand {

// Valid range of a number; bounds are inclusive unless marked open.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range half_open(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)
  bool contains(double v) const;
  std::string describe() const;
};

class ConfigDocument;  // owns the parsed YAML tree, the resolved tree and the key registry

class ConfigNode {
 public:
  // --- numbers with a physical dimension (SI number or "value unit" string) ---
  double quantity(std::string_view key, Dimension d, Range r, std::string_view doc);
  double quantity(std::string_view key, Dimension d, double default_si, Range r, std::string_view doc);
  // An optional quantity without a default: absent reads as nullopt (and stays absent in
  // the resolved case).
  std::optional<double> optional_quantity(std::string_view key, Dimension d, Range r, std::string_view doc);
  // --- plain values ---
  double number(std::string_view key, Range r, std::string_view doc);
  double number(std::string_view key, double def, Range r, std::string_view doc);
  long long integer(std::string_view key, Range r, std::string_view doc);
  long long integer(std::string_view key, long long def, Range r, std::string_view doc);
  bool boolean(std::string_view key, bool def, std::string_view doc);
  std::string text(std::string_view key, std::string_view doc);
  std::string text(std::string_view key, std::string_view def, std::string_view doc);
  // A name used as one file or folder name (the case, a stage): refused unless it is a single
  // path component of safe characters (see is_safe_name).
  std::string name(std::string_view key, std::string_view doc);
  std::string name(std::string_view key, std::string_view def, std::string_view doc);
  // A path to an input file, relative to the folder of the case file (absolute paths stay);
  // refused unless it names a readable regular file of at most max_bytes. Returns (and records
  // in the resolved case) the absolute path.
  std::string input_file(std::string_view key, std::uintmax_t max_bytes, std::string_view doc);
  // An index into a list of `count` entries (e.g. materials); the key reference shows the
  // range as [0, number of <what> - 1] rather than the figure of whichever case was read.
  long long index(std::string_view key, long long def, std::size_t count, std::string_view what,
                  std::string_view doc);
  // Replaces, in the key reference, the parts of an already read key that come from one
  // case's data (a list of its wall names, a default taken from its domain) by the rule;
  // empty arguments keep what was registered. The reference must not depend on which
  // cases were read, nor in which order.
  void document(std::string_view key, std::string_view kind, std::string_view default_text = {},
                std::string_view range = {});
  // One of a fixed set of words.
  std::string choice(std::string_view key, const std::vector<std::string>& options,
                     std::string_view def, std::string_view doc);
  std::string choice(std::string_view key, const std::vector<std::string>& options, std::string_view doc);
  // A list of words, each one of `options` (empty list when absent).
  std::vector<std::string> choice_list(std::string_view key, const std::vector<std::string>& options,
                                       std::string_view doc);
  // A list of quantities of one dimension, e.g. [1e5 Pa, 2e5 Pa].
  std::vector<double> quantity_list(std::string_view key, Dimension d, Range r, std::string_view doc);
  // A fixed-length vector of quantities, e.g. origin: [0, 0, 1 mm].
  std::vector<double> quantity_vector(std::string_view key, std::size_t n, Dimension d,
                                      std::string_view doc);
  std::vector<double> quantity_vector(std::string_view key, std::size_t n, Dimension d,
                                      const std::vector<double>& def, std::string_view doc);

  // --- structure ---
  bool has(std::string_view key) const;
  // A required / optional sub-mapping. An absent optional child reads as an empty mapping,
  // so its keys take their defaults.
  ConfigNode child(std::string_view key, std::string_view doc);
  std::optional<ConfigNode> optional_child(std::string_view key, std::string_view doc);
  // A list of mappings (e.g. stages, walls).
  std::vector<ConfigNode> list(std::string_view key, std::string_view doc);
  std::vector<ConfigNode> optional_list(std::string_view key, std::string_view doc);
  // Name of the single key present among alternatives (e.g. a `until:` that is either
  // `static`, `time` or `strain`); refuses none or several.
  std::string which_of(const std::vector<std::string>& alternatives, std::string_view doc);

  // Refuses every key of this mapping that no read asked for (with the nearest valid name).
  // Call after reading all keys of the mapping.
  void finish();

  // "file:line:column" of this mapping (or of one of its keys) and its key path.
  std::string where(std::string_view key = {}) const;
  std::string path() const;
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

  ConfigNode(std::shared_ptr<ConfigDocument> doc, std::string path, std::shared_ptr<YAML::Node> node,
             std::shared_ptr<YAML::Node> resolved);
  ConfigNode(const ConfigNode&);
  ConfigNode& operator=(const ConfigNode&);
  ~ConfigNode();

 private:
  static ConfigNode make(const std::shared_ptr<ConfigDocument>& doc, const std::string& path,
                         const std::string& pattern, const YAML::Node& node, const YAML::Node& resolved);
  ConfigNode sub_section(std::string_view key, const YAML::Node& value);  // a mapping under key
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Loads a case file (refusing a missing, empty, binary or malformed file with exit code 2)
// and applies `--set path.to.key=value` overrides before any read.
class CaseFile {
 public:
  // `kind` names the sort of file ("case", "sweep") for messages and the key reference.
  static CaseFile load(const std::string& filename, const std::vector<std::string>& overrides = {},
                       const std::string& kind = "case");
  ConfigNode root() const;
  // YAML text of the resolved case: every key that was read, with defaults filled in.
  std::string resolved_yaml() const;
  const std::string& filename() const;

 private:
  std::shared_ptr<ConfigDocument> doc_;
};

// True for a single path component of safe characters: 1 to 64 of [A-Za-z0-9._-], not
// starting with '.' or '-'. Case and stage names become file and folder names.
bool is_safe_name(std::string_view name);
inline constexpr std::size_t kMaxNameLength = 64;

// Largest case (or sweep) file read: a YAML case is a few kB; anything this big is a mistake.
inline constexpr std::uintmax_t kMaxCaseFileBytes = 64ull << 20;

// Every key any loader has read, as Markdown tables, one per kind of file.
std::string key_reference_markdown();

}  // namespace softsand
