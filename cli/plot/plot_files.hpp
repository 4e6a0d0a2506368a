// Reading petune's output files for the figures: one CSV reader (RFC 4180
// fields: quoted fields may hold commas, quotes and line breaks) and lookups
// in the JSON files. Throws petune::InputError naming the file and line.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace petune::cli::plots {

struct Csv {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<size_t> lines;  // 1-based line number where each row starts
};

// Parses CSV text (`file` names it in errors): the first record is the
// header, every other non-empty record must have as many fields.
Csv ParseCsv(const std::string& text, const std::string& file);
Csv ReadCsv(const std::filesystem::path& file);

// The field at (row, column) as a number; InputError when it is not one.
double Number(const Csv& csv, size_t row, size_t column);

// The index of the column named `name`, if any.
std::optional<size_t> ColumnIndex(const Csv& csv, const std::string& name);

// Member `key` of a JSON object; nothing when absent or not an object.
const nlohmann::json* Find(const nlohmann::json& object, const char* key);
std::optional<double> NumberAt(const nlohmann::json& object, const char* key);

bool IsFile(const std::filesystem::path& path);
bool Exists(const std::filesystem::path& path);

// "the paper's design (start)" when `problem` is the paper's example with
// its own design (examples/paper/problem.json), else "starting design".
std::string StartingLabel(const nlohmann::json* problem);

}  // namespace petune::cli::plots
