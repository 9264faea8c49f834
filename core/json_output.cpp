#include "core/json_output.hpp"

#include "core/error.hpp"
#include "core/fileio.hpp"

#include <cmath>

namespace softsand {
namespace {
void check(const nlohmann::json& j, const std::string& path) {
  if (j.is_number_float() && !std::isfinite(j.get<double>()))
    throw InstabilityError("non-finite value at '" + path + "' of a JSON output; nothing was written");
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) check(*it, path.empty() ? it.key() : path + "." + it.key());
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) check(j[i], path + "[" + std::to_string(i) + "]");
}
}  // namespace

void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& doc) {
  check(doc, "");
  write_file_atomic(path, doc.dump(2) + "\n");
}
}  // namespace softsand
