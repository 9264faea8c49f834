#include "core/config.hpp"

#include "core/error.hpp"
#include "core/fileio.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

namespace softsand {

// ---------------------------------------------------------------------------------------
// Shared state of one loaded case file.
class ConfigDocument {
 public:
  std::string filename;
  std::string kind = "case";
  YAML::Node root;
  YAML::Node resolved{YAML::NodeType::Map};
  std::set<std::string> overridden;  // key paths set with --set
};

namespace {

// The key reference: every key any loader asked for, by path pattern ("stages[].name").
struct KeyDoc {
  std::string kind, default_text, range, doc;
};
std::mutex g_registry_mutex;
std::map<std::string, KeyDoc>& registry() {
  static std::map<std::string, KeyDoc> r;
  return r;
}

std::string format_double(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    char ibuf[32];
    std::snprintf(ibuf, sizeof ibuf, "%.0f", v);
    if (std::strtod(ibuf, nullptr) == v && !(v == 0 && std::signbit(v))) return ibuf;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  // Prefer the shortest representation that reads back to the same double.
  for (int prec = 1; prec <= 17; ++prec) {
    char shorter[32];
    std::snprintf(shorter, sizeof shorter, "%.*g", prec, v);
    if (std::strtod(shorter, nullptr) == v) return shorter;
  }
  return buf;
}

// A bare number. `out_of_range` is set for a number that a double cannot hold (1e400,
// 1e-400), so that the message says so instead of "not a number".
bool parse_plain_double(const std::string& s, double& out, bool* out_of_range = nullptr) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = b + s.size();
  if (*b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, out);
  if (out_of_range) *out_of_range = ec == std::errc::result_out_of_range && p == e;
  return ec == std::errc{} && p == e;
}

[[noreturn]] void fail_out_of_range(const ConfigNode& n, std::string_view key, const std::string& text) {
  n.fail(key, "'" + text + "' is outside what a double can hold (magnitudes from about 2.2e-308 to 1.8e308; "
                           "it overflows or underflows)");
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& options) {
  std::string best;
  std::size_t best_d = static_cast<std::size_t>(-1);
  for (const std::string& o : options) {
    const std::size_t d = edit_distance(word, o);
    if (d < best_d) best_d = d, best = o;
  }
  // Only suggest something reasonably close.
  if (best_d > std::max<std::size_t>(2, word.size() / 2)) return {};
  return best;
}

std::string node_kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
    case YAML::NodeType::Null: return "nothing";
    default: return "an undefined value";
  }
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------
bool Range::contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::describe() const {
  const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
  if (lo_inf && hi_inf) return "any";
  std::string s = (lo_open || lo_inf) ? "(" : "[";
  s += lo_inf ? "-inf" : format_double(lo);
  s += ", ";
  s += hi_inf ? "inf" : format_double(hi);
  s += (hi_open || hi_inf) ? ")" : "]";
  return s;
}

// ---------------------------------------------------------------------------------------
struct ConfigNode::Impl {
  std::shared_ptr<ConfigDocument> doc;
  std::string path;     // "stages[2].until"
  std::string pattern;  // "stages[].until"
  YAML::Node node;      // the mapping read from (Null for an absent optional section)
  YAML::Node resolved;  // the same mapping in the resolved tree
  std::vector<std::string> asked;

  std::string key_path(std::string_view key) const {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
  }
  std::string key_pattern(std::string_view key) const {
    return pattern.empty() ? std::string(key) : pattern + "." + std::string(key);
  }
  YAML::Node get(std::string_view key) const {
    const YAML::Node& c = node;
    if (!c.IsMap()) return YAML::Node();
    return c[std::string(key)];
  }
  void ask(std::string_view key, std::string kind, std::string def, std::string range, std::string_view doc_text) {
    asked.emplace_back(key);
    std::lock_guard lock(g_registry_mutex);
    KeyDoc& entry = registry()[doc->kind + "\n" + key_pattern(key)];
    // An alternative of which_of that another case has read keeps what that read recorded
    // (the reference must not depend on the order in which cases are read).
    if (def.rfind("one of", 0) == 0 && !entry.kind.empty()) return;
    // A key that is one of several alternatives (which_of) keeps that description.
    if (entry.default_text.rfind("one of", 0) == 0 && def == "required") {
      entry.kind = std::move(kind);
      entry.range = std::move(range);
      entry.doc = std::string(doc_text);
      return;
    }
    entry = KeyDoc{std::move(kind), std::move(def), std::move(range), std::string(doc_text)};
  }
  // Message for a missing required key; points at a misspelt key when there is one.
  [[noreturn]] void missing(const ConfigNode& self, std::string_view key, const std::string& what) const {
    if (node.IsMap()) {
      std::vector<std::string> unread;
      for (auto it = node.begin(); it != node.end(); ++it) {
        const std::string k = it->first.Scalar();
        if (std::find(asked.begin(), asked.end(), k) == asked.end()) unread.push_back(k);
      }
      if (auto near = nearest(std::string(key), unread); !near.empty())
        self.fail(near, "unknown key; did you mean '" + std::string(key) + "'? (" + std::string(key) +
                            " is required: " + what + ")");
    }
    self.fail(key, "missing required key (" + what + ")");
  }
  std::string location(std::string_view key) const {
    const std::string kp = key_path(key);
    for (const std::string& o : doc->overridden)
      if (kp == o || kp.rfind(o + ".", 0) == 0 || kp.rfind(o + "[", 0) == 0)
        return doc->filename + " (--set " + o + ")";
    YAML::Mark m = node.Mark();
    if (!key.empty() && node.IsMap()) {
      for (auto it = node.begin(); it != node.end(); ++it)
        if (it->first.Scalar() == key) {
          m = it->second.Mark().is_null() ? it->first.Mark() : it->second.Mark();
          break;
        }
    }
    if (m.is_null() || node.IsNull()) {
      // An absent section: point at the nearest enclosing mapping we know of.
      return doc->filename;
    }
    return doc->filename + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  }
};

ConfigNode::ConfigNode(std::shared_ptr<ConfigDocument> doc, std::string path, std::shared_ptr<YAML::Node> node,
                       std::shared_ptr<YAML::Node> resolved)
    : impl_(std::make_unique<Impl>()) {
  impl_->doc = std::move(doc);
  impl_->path = path;
  impl_->pattern = path;
  impl_->node = *node;
  impl_->resolved = *resolved;
}
ConfigNode::ConfigNode(const ConfigNode& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
ConfigNode& ConfigNode::operator=(const ConfigNode& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
ConfigNode::~ConfigNode() = default;

std::string ConfigNode::path() const { return impl_->path; }
std::string ConfigNode::where(std::string_view key) const { return impl_->location(key); }

void ConfigNode::fail(std::string_view key, const std::string& message) const {
  const std::string kp = key.empty() ? impl_->path : impl_->key_path(key);
  throw InputError(impl_->location(key) + ": " + (kp.empty() ? "" : kp + ": ") + message);
}

bool ConfigNode::has(std::string_view key) const {
  YAML::Node v = impl_->get(key);
  return v.IsDefined() && !v.IsNull();
}

// --- quantities -------------------------------------------------------------------------
namespace {
double checked(const ConfigNode& n, std::string_view key, double v, Range r) {
  if (!std::isfinite(v)) n.fail(key, "value is not finite");
  if (!r.contains(v)) n.fail(key, "value " + format_double(v) + " is outside the valid range " + r.describe());
  return v;
}
}  // namespace

static double scalar_quantity(const ConfigNode& self, std::string_view key, const YAML::Node& v, Dimension d) {
  if (!v.IsScalar()) self.fail(key, "expected a " + describe(d) + ", got " + node_kind(v));
  const std::string s = v.Scalar();
  double x = 0;
  bool out_of_range = false;
  if (parse_plain_double(s, x, &out_of_range)) return x;  // a bare number is SI
  if (out_of_range) fail_out_of_range(self, key, s);
  std::string err;
  auto q = parse_quantity(s, &err);
  if (!q) self.fail(key, "expected a " + describe(d) + ", e.g. a number in SI units or '<number> <unit>': " + err);
  if (!(q->dimension == d))
    self.fail(key, "expected a " + describe(d) + ", got '" + s + "', which is a " + describe(q->dimension));
  return q->si_value;
}

double ConfigNode::quantity(std::string_view key, Dimension d, Range r, std::string_view doc) {
  impl_->ask(key, describe(d), "required", r.describe(), doc);
  YAML::Node v = impl_->get(key);
  if (!v.IsDefined() || v.IsNull()) impl_->missing(*this, key, "a " + describe(d));
  const double x = checked(*this, key, scalar_quantity(*this, key, v, d), r);
  impl_->resolved[std::string(key)] = format_double(x);
  return x;
}

double ConfigNode::quantity(std::string_view key, Dimension d, double def, Range r, std::string_view doc) {
  impl_->ask(key, describe(d), format_double(def), r.describe(), doc);
  YAML::Node v = impl_->get(key);
  double x = def;
  if (v.IsDefined() && !v.IsNull()) x = checked(*this, key, scalar_quantity(*this, key, v, d), r);
  impl_->resolved[std::string(key)] = format_double(x);
  return x;
}

std::optional<double> ConfigNode::optional_quantity(std::string_view key, Dimension d, Range r,
                                                  std::string_view doc) {
  impl_->ask(key, describe(d), "none", r.describe(), doc);
  YAML::Node v = impl_->get(key);
  if (!v.IsDefined() || v.IsNull()) return std::nullopt;
  const double x = checked(*this, key, scalar_quantity(*this, key, v, d), r);
  impl_->resolved[std::string(key)] = format_double(x);
  return x;
}

std::vector<double> ConfigNode::quantity_list(std::string_view key, Dimension d, Range r, std::string_view doc) {
  impl_->ask(key, "list of " + describe(d), "required", r.describe(), doc);
  YAML::Node v = impl_->get(key);
  if (!v.IsDefined() || v.IsNull()) impl_->missing(*this, key, "a list of " + describe(d));
  std::vector<double> out;
  if (v.IsScalar()) {
    out.push_back(checked(*this, key, scalar_quantity(*this, key, v, d), r));
  } else if (v.IsSequence()) {
    for (const auto& e : v) out.push_back(checked(*this, key, scalar_quantity(*this, key, e, d), r));
  } else {
    fail(key, "expected a list of " + describe(d) + ", got " + node_kind(v));
  }
  if (out.empty()) fail(key, "the list is empty");
  YAML::Node res(YAML::NodeType::Sequence);
  for (double x : out) res.push_back(format_double(x));
  impl_->resolved[std::string(key)] = res;
  return out;
}

std::vector<double> ConfigNode::quantity_vector(std::string_view key, std::size_t n, Dimension d,
                                                std::string_view doc) {
  impl_->ask(key, std::to_string(n) + " x " + describe(d), "required", "any", doc);
  if (!has(key)) impl_->missing(*this, key, "a list of " + std::to_string(n) + " values");
  return quantity_vector(key, n, d, {}, doc);
}

std::vector<double> ConfigNode::quantity_vector(std::string_view key, std::size_t n, Dimension d,
                                                const std::vector<double>& def, std::string_view doc) {
  if (!def.empty()) {
    std::string dt = "[";
    for (std::size_t i = 0; i < def.size(); ++i) dt += (i ? ", " : "") + format_double(def[i]);
    impl_->ask(key, std::to_string(n) + " x " + describe(d), dt + "]", "any", doc);
  }
  YAML::Node v = impl_->get(key);
  std::vector<double> out = def;
  if (v.IsDefined() && !v.IsNull()) {
    if (!v.IsSequence() || v.size() != n)
      fail(key, "expected a list of " + std::to_string(n) + " values (" + describe(d) + "), got " + node_kind(v));
    out.clear();
    for (const auto& e : v) out.push_back(checked(*this, key, scalar_quantity(*this, key, e, d), Range::any()));
  }
  YAML::Node res(YAML::NodeType::Sequence);
  res.SetStyle(YAML::EmitterStyle::Flow);
  for (double x : out) res.push_back(format_double(x));
  impl_->resolved[std::string(key)] = res;
  return out;
}

// --- plain values ------------------------------------------------------------------------
double ConfigNode::number(std::string_view key, Range r, std::string_view doc) {
  return quantity(key, dim::none, r, doc);
}
double ConfigNode::number(std::string_view key, double def, Range r, std::string_view doc) {
  return quantity(key, dim::none, def, r, doc);
}

static long long read_integer(const ConfigNode& self, std::string_view key, const YAML::Node& v, Range r) {
  double x = 0;
  bool out_of_range = false;
  if (v.IsScalar() && !parse_plain_double(v.Scalar(), x, &out_of_range) && out_of_range)
    fail_out_of_range(self, key, v.Scalar());
  if (!v.IsScalar() || !parse_plain_double(v.Scalar(), x))
    self.fail(key, "expected an integer, got " + node_kind(v));
  if (x != std::floor(x) || std::fabs(x) > 9.0e15) self.fail(key, "expected an integer, got " + v.Scalar());
  checked(self, key, x, r);
  return static_cast<long long>(x);
}

long long ConfigNode::integer(std::string_view key, Range r, std::string_view doc) {
  impl_->ask(key, "integer", "required", r.describe(), doc);
  YAML::Node v = impl_->get(key);
  if (!v.IsDefined() || v.IsNull()) impl_->missing(*this, key, "an integer");
  const long long x = read_integer(*this, key, v, r);
  impl_->resolved[std::string(key)] = x;
  return x;
}

long long ConfigNode::integer(std::string_view key, long long def, Range r, std::string_view doc) {
  impl_->ask(key, "integer", std::to_string(def), r.describe(), doc);
  YAML::Node v = impl_->get(key);
  const long long x = (v.IsDefined() && !v.IsNull()) ? read_integer(*this, key, v, r) : def;
  impl_->resolved[std::string(key)] = x;
  return x;
}

bool ConfigNode::boolean(std::string_view key, bool def, std::string_view doc) {
  impl_->ask(key, "true/false", def ? "true" : "false", "", doc);
  YAML::Node v = impl_->get(key);
  bool x = def;
  if (v.IsDefined() && !v.IsNull()) {
    if (!v.IsScalar() || !YAML::convert<bool>::decode(v, x)) fail(key, "expected true or false, got " + node_kind(v));
  }
  impl_->resolved[std::string(key)] = x;
  return x;
}

std::string ConfigNode::text(std::string_view key, std::string_view doc) {
  impl_->ask(key, "text", "required", "", doc);
  YAML::Node v = impl_->get(key);
  if (!v.IsDefined() || v.IsNull()) impl_->missing(*this, key, "a text");
  if (!v.IsScalar()) fail(key, "expected a text, got " + node_kind(v));
  impl_->resolved[std::string(key)] = v.Scalar();
  return v.Scalar();
}

std::string ConfigNode::text(std::string_view key, std::string_view def, std::string_view doc) {
  impl_->ask(key, "text", "'" + std::string(def) + "'", "", doc);
  YAML::Node v = impl_->get(key);
  std::string x(def);
  if (v.IsDefined() && !v.IsNull()) {
    if (!v.IsScalar()) fail(key, "expected a text, got " + node_kind(v));
    x = v.Scalar();
  }
  impl_->resolved[std::string(key)] = x;
  return x;
}

bool is_safe_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameLength || name[0] == '.' || name[0] == '-') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
           c == '-';
  });
}

static std::string checked_name(const ConfigNode& self, std::string_view key, const std::string& x) {
  if (is_safe_name(x)) return x;
  std::string shown = x.size() > 40 ? x.substr(0, 40) + "..." : x;
  for (char& c : shown)
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  self.fail(key, "'" + shown + "' (" + std::to_string(x.size()) +
                     " characters) is not a valid name: a name becomes a file or folder name, so it must be 1 to " +
                     std::to_string(kMaxNameLength) +
                     " of the characters A-Z a-z 0-9 . _ - and must not start with '.' or '-'");
}

std::string ConfigNode::name(std::string_view key, std::string_view doc) {
  const std::string x = text(key, doc);
  return checked_name(*this, key, x);
}

std::string ConfigNode::name(std::string_view key, std::string_view def, std::string_view doc) {
  const std::string x = text(key, def, doc);
  return checked_name(*this, key, x);
}

std::string ConfigNode::input_file(std::string_view key, std::uintmax_t max_bytes, std::string_view doc) {
  const std::string rel = text(key, doc);
  if (rel.empty()) fail(key, "the file name is empty");
  namespace fs = std::filesystem;
  // Relative to the case file's folder, as a sweep's `case:` is: the case runs the same from
  // any working directory.
  fs::path p(rel);
  if (p.is_relative()) p = fs::path(impl_->doc->filename).parent_path() / p;
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec).lexically_normal();
  if (ec) abs = p;
  if (const std::string why = input_file_problem(abs, max_bytes); !why.empty())
    fail(key, "cannot read '" + rel + "' (" + abs.string() + ", relative paths are relative to the case file's " +
                  "folder): " + why);
  impl_->resolved[std::string(key)] = abs.string();
  return abs.string();
}

long long ConfigNode::index(std::string_view key, long long def, std::size_t count, std::string_view what,
                            std::string_view doc) {
  const Range r = Range::closed(0, static_cast<double>(count) - 1);
  const long long x = integer(key, def, r, doc);
  document(key, {}, {}, "[0, number of " + std::string(what) + " - 1]");  // the rule, not this case's figure
  return x;
}

void ConfigNode::document(std::string_view key, std::string_view kind, std::string_view default_text,
                          std::string_view range) {
  std::lock_guard lock(g_registry_mutex);
  KeyDoc& entry = registry()[impl_->doc->kind + "\n" + impl_->key_pattern(key)];
  if (!kind.empty()) entry.kind = std::string(kind);
  if (!default_text.empty()) entry.default_text = std::string(default_text);
  if (!range.empty()) entry.range = std::string(range);
}

static std::string checked_choice(const ConfigNode& self, std::string_view key, const std::string& x,
                                  const std::vector<std::string>& options) {
  if (std::find(options.begin(), options.end(), x) != options.end()) return x;
  std::string msg = "'" + x + "' is not one of: " + join(options);
  if (auto n = nearest(x, options); !n.empty()) msg += "; did you mean '" + n + "'?";
  self.fail(key, msg);
}

std::vector<std::string> ConfigNode::choice_list(std::string_view key, const std::vector<std::string>& options,
                                                 std::string_view doc) {
  impl_->ask(key, "list of: " + join(options), "[]", "", doc);
  YAML::Node v = impl_->get(key);
  std::vector<std::string> out;
  if (!v.IsDefined() || v.IsNull()) return out;
  if (v.IsScalar()) {
    out.push_back(checked_choice(*this, key, v.Scalar(), options));
  } else if (v.IsSequence()) {
    for (const auto& e : v) {
      if (!e.IsScalar()) fail(key, "expected a list of words, got " + node_kind(e));
      out.push_back(checked_choice(*this, key, e.Scalar(), options));
    }
  } else {
    fail(key, "expected a list of: " + join(options) + "; got " + node_kind(v));
  }
  YAML::Node res(YAML::NodeType::Sequence);
  res.SetStyle(YAML::EmitterStyle::Flow);
  for (const auto& x : out) res.push_back(x);
  impl_->resolved[std::string(key)] = res;
  return out;
}

std::string ConfigNode::choice(std::string_view key, const std::vector<std::string>& options, std::string_view def,
                               std::string_view doc) {
  impl_->ask(key, "one of: " + join(options), "'" + std::string(def) + "'", "", doc);
  YAML::Node v = impl_->get(key);
  std::string x(def);
  if (v.IsDefined() && !v.IsNull()) {
    if (!v.IsScalar()) fail(key, "expected one of: " + join(options) + "; got " + node_kind(v));
    x = checked_choice(*this, key, v.Scalar(), options);
  }
  impl_->resolved[std::string(key)] = x;
  return x;
}

std::string ConfigNode::choice(std::string_view key, const std::vector<std::string>& options, std::string_view doc) {
  impl_->ask(key, "one of: " + join(options), "required", "", doc);
  YAML::Node v = impl_->get(key);
  if (!v.IsDefined() || v.IsNull()) impl_->missing(*this, key, "one of: " + join(options));
  if (!v.IsScalar()) fail(key, "expected one of: " + join(options) + "; got " + node_kind(v));
  const std::string x = checked_choice(*this, key, v.Scalar(), options);
  impl_->resolved[std::string(key)] = x;
  return x;
}

// --- structure ---------------------------------------------------------------------------
ConfigNode ConfigNode::make(const std::shared_ptr<ConfigDocument>& doc, const std::string& path,
                            const std::string& pattern, const YAML::Node& node, const YAML::Node& resolved) {
  ConfigNode c(doc, path, std::make_shared<YAML::Node>(node), std::make_shared<YAML::Node>(resolved));
  c.impl_->pattern = pattern;  // differs from the path inside lists ("stages[]" vs "stages[2]")
  return c;
}

ConfigNode ConfigNode::sub_section(std::string_view key, const YAML::Node& v) {
  if (!v.IsMap() && !v.IsNull()) fail(key, "expected a mapping of keys, got " + node_kind(v));
  impl_->resolved[std::string(key)] = YAML::Node(YAML::NodeType::Map);
  return make(impl_->doc, impl_->key_path(key), impl_->key_pattern(key), v, impl_->resolved[std::string(key)]);
}

ConfigNode ConfigNode::child(std::string_view key, std::string_view doc) {
  impl_->ask(key, "section", "required", "", doc);
  YAML::Node v = impl_->get(key);
  if (!v.IsDefined()) impl_->missing(*this, key, "a section");
  return sub_section(key, v);
}

std::optional<ConfigNode> ConfigNode::optional_child(std::string_view key, std::string_view doc) {
  impl_->ask(key, "section", "optional", "", doc);
  YAML::Node v = impl_->get(key);
  if (!v.IsDefined()) return std::nullopt;
  return sub_section(key, v);
}

std::vector<ConfigNode> ConfigNode::optional_list(std::string_view key, std::string_view doc) {
  if (std::find(impl_->asked.begin(), impl_->asked.end(), std::string(key)) == impl_->asked.end())
    impl_->ask(key, "list of sections", "optional", "", doc);
  YAML::Node v = impl_->get(key);
  std::vector<ConfigNode> out;
  if (!v.IsDefined() || v.IsNull()) return out;
  if (!v.IsSequence()) fail(key, "expected a list of mappings, got " + node_kind(v));
  impl_->resolved[std::string(key)] = YAML::Node(YAML::NodeType::Sequence);
  YAML::Node res = impl_->resolved[std::string(key)];
  for (std::size_t i = 0; i < v.size(); ++i) {
    YAML::Node e = v[i];
    const std::string p = impl_->key_path(key) + "[" + std::to_string(i) + "]";
    if (!e.IsMap()) {
      throw InputError(impl_->location(key) + ": " + p + ": expected a mapping, got " + node_kind(e));
    }
    res.push_back(YAML::Node(YAML::NodeType::Map));
    out.push_back(make(impl_->doc, p, impl_->key_pattern(key) + "[]", e, res[i]));
  }
  return out;
}

std::vector<ConfigNode> ConfigNode::list(std::string_view key, std::string_view doc) {
  impl_->ask(key, "list of sections", "required", "", doc);
  if (!has(key)) impl_->missing(*this, key, "a list");
  auto out = optional_list(key, doc);
  if (out.empty()) fail(key, "the list is empty");
  return out;
}

std::string ConfigNode::which_of(const std::vector<std::string>& alternatives, std::string_view doc) {
  for (const auto& a : alternatives) {
    impl_->ask(a, "", "one of " + join(alternatives), "", doc);
    impl_->asked.pop_back();  // asked for real when the caller reads it
  }
  std::vector<std::string> present;
  for (const auto& a : alternatives)
    if (impl_->get(a).IsDefined()) present.push_back(a);
  if (present.size() == 1) return present.front();
  if (present.empty()) fail("", "expected one of the keys: " + join(alternatives));
  fail(present[1], "only one of " + join(alternatives) + " may be given, found " + join(present));
}

void ConfigNode::finish() {
  const YAML::Node& n = impl_->node;
  if (n.IsNull() || !n.IsDefined()) return;
  if (!n.IsMap()) fail("", "expected a mapping of keys, got " + node_kind(n));
  std::set<std::string> seen;
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar()) fail("", "a key must be a plain word");
    const std::string k = it->first.Scalar();
    if (!seen.insert(k).second) fail(k, "key given twice");
    if (std::find(impl_->asked.begin(), impl_->asked.end(), k) == impl_->asked.end()) {
      std::string msg = "unknown key";
      if (auto near = nearest(k, impl_->asked); !near.empty()) msg += "; did you mean '" + near + "'?";
      else if (!impl_->asked.empty()) msg += "; valid keys here: " + join(impl_->asked);
      fail(k, msg);
    }
  }
}

// ---------------------------------------------------------------------------------------
namespace {

std::string read_text_file(const std::string& filename) {
  if (const std::string why = input_file_problem(filename, kMaxCaseFileBytes); !why.empty())
    throw InputError(filename + ": cannot read it: " + why + " (expected a YAML text file)");
  std::ifstream in(filename, std::ios::binary);
  if (!in) throw InputError(filename + ": cannot open the file (does it exist and is it readable?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(filename + ": error while reading the case file");
  std::string text = ss.str();
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(filename + ": the case file is empty");
  // Refuse binary data: NUL bytes or control characters other than tab/newline.
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == 0 || (c < 0x20 && c != '\t' && c != '\n' && c != '\r'))
      throw InputError(filename + ": not a text file (binary byte 0x" +
                       [&] { char b[4]; std::snprintf(b, sizeof b, "%02x", c); return std::string(b); }() +
                       " at offset " + std::to_string(i) + "); a case file is YAML text");
  }
  return text;
}

void apply_override(ConfigDocument& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + assignment + ": expected path.to.key=value");
  const std::string path = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  // An empty value would read as "absent" and silently restore the default.
  if (value.find_first_not_of(" \t") == std::string::npos)
    throw InputError("--set " + assignment + ": the value is empty; give path.to.key=value");
  if (path.front() == '.' || path.back() == '.' || path.find("..") != std::string::npos)
    throw InputError("--set " + assignment + ": empty component in key path '" + path + "'");
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw InputError("--set " + assignment + ": empty component in key path");
    parts.push_back(p);
  }
  YAML::Node cur;
  cur.reset(doc.root);
  std::string canonical;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    const bool last = i + 1 == parts.size();
    YAML::Node next;
    if (cur.IsSequence()) {
      std::size_t idx = 0;
      auto [ptr, ec] = std::from_chars(p.data(), p.data() + p.size(), idx);
      if (ec != std::errc{} || ptr != p.data() + p.size() || idx >= cur.size())
        throw InputError("--set " + assignment + ": '" + canonical + "' is a list of " + std::to_string(cur.size()) +
                         " entries; '" + p + "' is not a valid index");
      canonical += "[" + p + "]";
      if (last) {
        cur[idx] = YAML::Load(value);
        break;
      }
      next = cur[idx];
    } else {
      if (!cur.IsMap() && !cur.IsNull())
        throw InputError("--set " + assignment + ": '" + canonical + "' is a value, not a section");
      canonical += (canonical.empty() ? "" : ".") + p;
      if (last) {
        try {
          cur[p] = YAML::Load(value);
        } catch (const YAML::Exception& e) {
          throw InputError("--set " + assignment + ": the value is not valid YAML: " + e.msg);
        }
        break;
      }
      if (!cur[p].IsDefined() || cur[p].IsNull()) cur[p] = YAML::Node(YAML::NodeType::Map);
      next = cur[p];
    }
    cur.reset(next);  // rebind the handle (plain assignment would overwrite the node)
  }
  doc.overridden.insert(canonical);
}

}  // namespace

CaseFile CaseFile::load(const std::string& filename, const std::vector<std::string>& overrides,
                        const std::string& kind) {
  auto doc = std::make_shared<ConfigDocument>();
  doc->filename = filename;
  doc->kind = kind;
  const std::string text = read_text_file(filename);
  try {
    doc->root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(filename + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                     ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(filename + ": YAML error: " + e.msg);
  }
  if (!doc->root.IsMap())
    throw InputError(filename + ": the top level of a case file must be a mapping of sections, got " +
                     node_kind(doc->root));
  for (const std::string& o : overrides) apply_override(*doc, o);
  CaseFile cf;
  cf.doc_ = std::move(doc);
  return cf;
}

ConfigNode CaseFile::root() const {
  return ConfigNode(doc_, "", std::make_shared<YAML::Node>(doc_->root), std::make_shared<YAML::Node>(doc_->resolved));
}

std::string CaseFile::resolved_yaml() const {
  YAML::Emitter out;
  out << doc_->resolved;
  return std::string(out.c_str()) + "\n";
}

const std::string& CaseFile::filename() const { return doc_->filename; }

std::string key_reference_markdown() {
  std::lock_guard lock(g_registry_mutex);
  std::ostringstream os;
  std::string current;
  for (const auto& [key, d] : registry()) {
    const auto nl = key.find('\n');
    const std::string kind = key.substr(0, nl), pattern = key.substr(nl + 1);
    if (kind != current) {
      os << (current.empty() ? "" : "\n") << "## " << kind << " files\n\n";
      os << "| key | type or dimension | default | valid range | meaning |\n";
      os << "|---|---|---|---|---|\n";
      current = kind;
    }
    os << "| `" << pattern << "` | " << d.kind << " | " << d.default_text << " | " << d.range << " | " << d.doc
       << " |\n";
  }
  return os.str();
}

}  // namespace softsand
