#pragma once
// The small CSV reading the CLI's result tables need (ours: one line per row, "quoted" cells may
// hold commas), and numbers parsed with an error that says where.
#include <stdexcept>
#include <string>
#include <vector>

namespace dibble {

inline std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) out.push_back(cur), cur.clear();
    else cur += c;
  }
  out.push_back(cur);
  return out;
}

// `text` as a number; otherwise an error naming `where` (a file and line, an option) and the text.
inline double parse_number(const std::string& text, const std::string& where) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || text.find_first_not_of(" \t\r", used) != std::string::npos)
    throw std::invalid_argument(where + ": '" + text + "' is not a number");
  return v;
}

}  // namespace dibble
