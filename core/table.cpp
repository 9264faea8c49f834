#include "core/table.hpp"

#include "core/error.hpp"
#include "core/fileio.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace softsand {

CsvSeries::CsvSeries(std::filesystem::path path, std::vector<std::string> columns)
    : path_(std::move(path)), columns_(std::move(columns)) {}

void CsvSeries::add(const std::vector<double>& row) {
  if (row.size() != columns_.size())
    throw IoError(path_.string() + ": row of " + std::to_string(row.size()) + " values for " +
                  std::to_string(columns_.size()) + " columns");
  for (std::size_t i = 0; i < row.size(); ++i)
    if (!std::isfinite(row[i]))
      throw InstabilityError("non-finite value in column '" + columns_[i] + "' of " + path_.filename().string() +
                             "; the row was not written");
  data_.push_back(row);
}

void CsvSeries::flush() const {
  if (path_.empty()) return;
  std::string out;
  for (std::size_t i = 0; i < columns_.size(); ++i) out += (i ? "," : "") + columns_[i];
  out += "\n";
  char buf[40];
  for (const auto& row : data_) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%s%.10g", i ? "," : "", row[i]);
      out += buf;
    }
    out += "\n";
  }
  write_file_atomic(path_, out);
}

}  // namespace softsand
