// Fuzz-style agreement of `check` and `run`: every key of small shipped cases, at every level,
// is dropped, renamed, given a value of the wrong type and an absurd number (-1e300, 1e-300). For each mutant,
// `check` and `run --until-stage <first stage>` must agree: both refuse with exit code 2, or
// both accept. Neither may exit 1 (internal error) or die from a signal. The mutants are
// enumerated in a fixed order, so a failure names the same mutant on every machine.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt): end-to-end runs of the softsand program.
TEST_SUITE_BEGIN("apps");

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cstdlib>
#include <initializer_list>
#include <string_view>
#include <memory>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

// SOFTSAND_TEST_EXE runs the mutants through another build (e.g. main's).
const std::string kExe = std::getenv("SOFTSAND_TEST_EXE") ? std::getenv("SOFTSAND_TEST_EXE") : SOFTSAND_EXE;
const fs::path kSrc = SOFTSAND_SOURCE;

// Concatenation by append: g++ 12 warns falsely (-Wrestrict) on "literal" + std::string chains.
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string s;
  for (std::string_view p : parts) s.append(p);
  return s;
}

std::string quote(const std::string& text) {
  std::string q(1, '\'');
  q.append(text);
  q.push_back('\'');
  return q;
}

// Exit code of a command (stdout and stderr discarded); -1 when it died from a signal.
int exit_code(const std::string& cmd) {
  const int status = std::system(cat({cmd, " >/dev/null 2>&1"}).c_str());
  if (!WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

struct Mutant {
  std::string what;  // e.g. "rename stages[0].until.time"
  YAML::Node doc;
};

// Every mapping key under `node` (path-named), depth first, in document order.
void collect_keys(const YAML::Node& node, const std::string& path, std::vector<std::vector<std::string>>& out,
                  std::vector<std::string> trail) {
  if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      std::vector<std::string> t = trail;
      t.push_back(it->first.Scalar());
      out.push_back(t);
      collect_keys(it->second, cat({path, ".", it->first.Scalar()}), out, t);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      std::vector<std::string> t = trail;
      t.push_back(cat({"#", std::to_string(i)}));
      collect_keys(node[i], cat({path, "[", std::to_string(i), "]"}), out, t);
    }
  }
}

std::string describe(const std::vector<std::string>& trail) {
  std::string s;
  for (const std::string& p : trail)
    s.append(p[0] == '#' ? cat({"[", p.substr(1), "]"}) : cat({s.empty() ? "" : ".", p}));
  return s;
}

// The parent mapping of the key at `trail` in a deep copy of `doc` (YAML::Clone).
YAML::Node parent_of(YAML::Node root, const std::vector<std::string>& trail) {
  YAML::Node cur = root;
  for (std::size_t i = 0; i + 1 < trail.size(); ++i) {
    const std::string& p = trail[i];
    YAML::Node next = p[0] == '#' ? cur[std::stoul(p.substr(1))] : cur[p];
    cur.reset(next);
  }
  return cur;
}

std::vector<Mutant> mutants(const YAML::Node& original) {
  std::vector<std::vector<std::string>> keys;
  collect_keys(original, "", keys, {});
  std::vector<Mutant> out;
  for (const auto& trail : keys) {
    const std::string key = trail.back();
    const std::string name = describe(trail);
    {
      YAML::Node d = YAML::Clone(original);
      parent_of(d, trail).remove(key);
      out.push_back({cat({"drop ", name}), d});
    }
    {
      YAML::Node d = YAML::Clone(original);
      YAML::Node p = parent_of(d, trail);
      YAML::Node v = YAML::Clone(p[key]);
      p.remove(key);
      p[cat({key, "x"})] = v;
      out.push_back({cat({"rename ", name}), d});
    }
    {
      YAML::Node d = YAML::Clone(original);
      YAML::Node p = parent_of(d, trail);
      if (p[key].IsScalar()) {
        YAML::Node m(YAML::NodeType::Map);
        m["a"] = 1;
        p[key] = m;
      } else {
        p[key] = "abc";
      }
      out.push_back({cat({"wrong type ", name}), d});
    }
    // Large positive values are left out: a stage of 1e300 s is refused by no range below
    // 1e4 s and would run for hours (a step-count limit at input would be needed).
    for (const char* absurd : {"-1e300", "1e-300"}) {
      YAML::Node d = YAML::Clone(original);
      YAML::Node p = parent_of(d, trail);
      if (!p[key].IsScalar()) continue;
      p[key] = absurd;
      out.push_back({cat({"set ", name, "=", absurd}), d});
    }
  }
  return out;
}

std::string emit(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return std::string(e.c_str()) + "\n";
}

// First stage name of a mutant (what `--until-stage` is given), or a placeholder.
std::string first_stage(const YAML::Node& d) {
  if (!d.IsMap()) return "none";
  const YAML::Node st = d["stages"];
  if (!st.IsDefined() || !st.IsSequence() || st.size() == 0 || !st[0].IsMap()) return "none";
  const YAML::Node name = st[0]["name"];
  return name.IsDefined() && name.IsScalar() ? name.Scalar() : "none";
}

void agree_on_mutants(const std::string& case_name, const std::vector<std::string>& side_files) {
  const fs::path src = kSrc / "tests" / "cases" / case_name;
  const YAML::Node original = YAML::LoadFile(src.string());
  std::string leaf = "softsand_fuzz_";
  leaf.append(std::to_string(::getpid())).append("_").append(src.stem().string());  // /tmp is shared
  const fs::path d = fs::temp_directory_path() / leaf;
  fs::remove_all(d);
  fs::create_directories(d);
  for (const std::string& f : side_files) fs::copy_file(kSrc / "tests" / "cases" / f, d / f);
  int n = 0, refused = 0, disagreed = 0;
  for (const Mutant& m : mutants(original)) {
    const fs::path file = d / cat({"m", std::to_string(n), ".yaml"});
    std::ofstream(file) << emit(m.doc);
    const int c = exit_code(cat({quote(kExe), " check ", quote(file.string())}));
    const fs::path out = d / cat({"run", std::to_string(n)});
    const int r = exit_code(cat({quote(kExe), " run ", quote(file.string()), " --threads 1 --until-stage ",
                                 quote(first_stage(m.doc)), " --out ", quote(out.string())}));
    INFO(case_name, ": mutant ", n, " (", m.what, ", ", file.string(), "): check exit ", c, ", run exit ", r);
    CHECK(c != 1);
    CHECK(c != -1);
    CHECK(r != 1);
    CHECK(r != -1);
    CHECK((c == 2) == (r == 2));
    CHECK((c == 0 || c == 2));
    refused += c == 2;
    disagreed += (c == 2) != (r == 2) || c == 1 || r == 1 || c == -1 || r == -1;
    fs::remove_all(out);
    ++n;
  }
  MESSAGE(case_name, ": ", n, " mutants, ", refused, " refused by check and run alike");
  CHECK(n > 50);
  CHECK(refused > n / 2);  // most mutants break the case; a loader that accepts anything fails here
  if (disagreed == 0) fs::remove_all(d);  // the mutants are kept for inspection when one fails
}

}  // namespace

TEST_CASE("fuzz: check and run agree on mutants of a case read from a particle file") {
  agree_on_mutants("shapes_b.yaml", {"shapes_b.csv"});
}

TEST_CASE("fuzz: check and run agree on mutants of a case with every shape and a fluid section") {
  agree_on_mutants("shapes_a.yaml", {});
}
