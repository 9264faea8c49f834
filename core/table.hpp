#pragma once
// A CSV time series kept in memory and rewritten atomically on flush(), so a reader never
// sees a half-written line and an interrupted run leaves the rows up to its last flush.
#include <filesystem>
#include <string>
#include <vector>

namespace softsand {

class CsvSeries {
 public:
  CsvSeries() = default;
  CsvSeries(std::filesystem::path path, std::vector<std::string> columns);
  // Appends one row; refuses (InstabilityError) a non-finite value, naming the column.
  void add(const std::vector<double>& row);
  void flush() const;
  std::size_t rows() const { return data_.size(); }
  const std::vector<std::vector<double>>& data() const { return data_; }
  const std::vector<std::string>& columns() const { return columns_; }
  bool active() const { return !path_.empty(); }

 private:
  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> data_;
};

}  // namespace softsand
