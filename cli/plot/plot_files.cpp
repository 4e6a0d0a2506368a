#include "plot_files.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::cli::plots {

namespace fs = std::filesystem;

Csv ParseCsv(const std::string& text, const std::string& file) {
  Csv csv;
  csv.file = file;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false;      // inside a quoted field
  bool was_quoted = false;  // the current field was quoted (a blank line is no record)
  bool have_header = false;
  size_t line = 1, record_line = 1;
  const auto end_record = [&] {
    const bool blank = record.empty() && field.empty() && !was_quoted;
    if (!blank) {
      record.push_back(std::move(field));
      if (!have_header) {
        csv.header = std::move(record);
        have_header = true;
      } else {
        if (record.size() != csv.header.size()) {
          throw InputError(file + ":" + std::to_string(record_line),
                           "expected " + std::to_string(csv.header.size()) + " fields, found " +
                               std::to_string(record.size()));
        }
        csv.rows.push_back(std::move(record));
        csv.lines.push_back(record_line);
      }
    }
    record.clear();
    field.clear();
    was_quoted = false;
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
    } else if (c == '"' && field.empty()) {
      quoted = was_quoted = true;
    } else if (c == ',') {
      record.push_back(std::move(field));
      field.clear();
      was_quoted = false;
    } else if (c == '\n') {
      end_record();
      record_line = ++line;
    } else if (c != '\r') {
      field += c;
    }
  }
  if (quoted) throw InputError(file + ":" + std::to_string(record_line), "unterminated quote");
  end_record();
  if (!have_header) throw InputError(file, "empty file (expected a header line)");
  return csv;
}

Csv ReadCsv(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseCsv(text.str(), file.string());
}

double Number(const Csv& csv, size_t row, size_t column) {
  const std::string& text = csv.rows[row][column];
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    throw InputError(csv.file + ":" + std::to_string(csv.lines[row]),
                     "column '" + csv.header[column] + "': not a number: '" + text + "'");
  }
  return value;
}

std::optional<size_t> ColumnIndex(const Csv& csv, const std::string& name) {
  for (size_t c = 0; c < csv.header.size(); ++c) {
    if (csv.header[c] == name) return c;
  }
  return std::nullopt;
}

const nlohmann::json* Find(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

std::optional<double> NumberAt(const nlohmann::json& object, const char* key) {
  const nlohmann::json* value = Find(object, key);
  if (value == nullptr || !value->is_number()) return std::nullopt;
  return value->get<double>();
}

bool IsFile(const fs::path& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

bool Exists(const fs::path& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

std::string StartingLabel(const nlohmann::json* problem) {
  if (problem != nullptr && *problem == io::ProblemToJson(PaperExampleProblem()))
    return "the paper's design (start)";
  return "starting design";
}

}  // namespace petune::cli::plots
