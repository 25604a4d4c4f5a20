// Reader for the reference tables (tab-separated, '#' comments) vendored in tests/data/reference
// vendored in tests/data/reference (tests/data/README.md), read at test time so that the numbers
// stay independent ground truth, also in a package build without ../shared.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace probe::testing {

struct ReferenceTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;

  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double number(std::size_t row, const std::string& name) const {
    return std::strtod(rows[row][column(name)].c_str(), nullptr);
  }
  const std::string& text(std::size_t row, const std::string& name) const {
    return rows[row][column(name)];
  }
};

inline std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, '\t')) out.push_back(field);
  return out;
}

// file: name under tests/data/reference. header_in_comment: the column names are the last comment
// line ("# model\t..."), as in ratio_maxmin.tsv.
inline ReferenceTable read_reference(const std::string& file, bool header_in_comment = false) {
  const std::string path = std::string(PROBE_TEST_DATA) + "/reference/" + file;
  std::ifstream in(path);
  ReferenceTable t;
  if (!in) {
    ADD_FAILURE() << "cannot read " << path;
    return t;
  }
  std::string line, last_comment;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      last_comment = line;
      continue;
    }
    if (t.columns.empty()) {
      if (header_in_comment) {
        t.columns = split_tabs(last_comment.substr(last_comment.find_first_not_of("# ")));
      } else {
        t.columns = split_tabs(line);
        continue;
      }
    }
    t.rows.push_back(split_tabs(line));
  }
  return t;
}

// Half a unit in the last printed digit of a table cell ("3.46252" → 5e-6): the rounding error
// of the reference value itself.
inline double half_last_digit(const std::string& cell) {
  const auto dot = cell.find('.');
  if (dot == std::string::npos) return 0.5;
  int decimals = 0;
  for (std::size_t i = dot + 1; i < cell.size() && cell[i] >= '0' && cell[i] <= '9'; ++i) ++decimals;
  double h = 0.5;
  for (int i = 0; i < decimals; ++i) h /= 10;
  return h;
}

}  // namespace probe::testing
