#pragma once
// summary.json and other JSON outputs (nlohmann::json), written atomically. A non-finite
// number anywhere in the document is refused, naming its key path.
#include <filesystem>
#include <nlohmann/json.hpp>

namespace softsand {
void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& doc);
}
