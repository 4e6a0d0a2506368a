#include "usage.hpp"

#include <algorithm>
#include <iostream>
#include <limits>

namespace petune::cli {

int EditDistance(const std::string& a, const std::string& b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

std::vector<std::string> NearestNames(const std::string& word,
                                      const std::vector<std::string>& candidates) {
  // A third of the word's length (at least 1, at most 3) keeps "simulat" ->
  // "simulate" and "tnue" -> "tune" but not "x" -> "tune".
  const int limit = std::clamp(static_cast<int>(word.size()) / 3, 1, 3);
  int best = std::numeric_limits<int>::max();
  std::vector<std::string> nearest;
  for (const std::string& name : candidates) {
    const int distance = EditDistance(word, name);
    if (distance > limit || distance > best) continue;
    if (distance < best) nearest.clear();
    best = distance;
    nearest.push_back(name);
  }
  if (!nearest.empty() || word.empty()) return nearest;
  for (const std::string& name : candidates) {
    if (name.rfind(word, 0) == 0) nearest.push_back(name);
  }
  return nearest;
}

std::vector<std::string> CommandNames(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* command : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (!command->get_group().empty()) names.push_back(command->get_name());
  }
  return names;
}

namespace {

// "'a'", "'a' or 'b'", "'a', 'b' or 'c'".
std::string Alternatives(const std::vector<std::string>& names) {
  std::string text;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) text += i + 1 == names.size() ? " or " : ", ";
    text += "'" + names[i] + "'";
  }
  return text;
}

std::string Joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

void UnknownCommand(const CLI::App& app, const std::string& word) {
  const std::vector<std::string> commands = CommandNames(app);
  const std::vector<std::string> nearest = NearestNames(word, commands);
  std::cerr << "petune: unknown command '" << word << "'";
  if (!nearest.empty()) {
    std::cerr << "; did you mean " << Alternatives(nearest) << "?\n";
  } else {
    std::cerr << "; the commands are " << Joined(commands) << " (petune --help)\n";
  }
}

bool IsCommand(const CLI::App& app, const std::string& word) {
  const std::vector<std::string> commands = CommandNames(app);
  return std::find(commands.begin(), commands.end(), word) != commands.end();
}

}  // namespace

std::optional<std::vector<std::string>> CheckCommandLine(const CLI::App& app,
                                                         std::vector<std::string> args) {
  if (args.empty()) {
    std::cerr << "petune: a command is required: " << Joined(CommandNames(app))
              << " (petune help COMMAND)\n";
    return std::nullopt;
  }
  const std::string& first = args.front();
  if (first == "help") {
    if (args.size() == 1 || args[1] == "help") return std::vector<std::string>{"--help"};
    if (!IsCommand(app, args[1])) {
      UnknownCommand(app, args[1]);
      return std::nullopt;
    }
    return std::vector<std::string>{args[1], "--help"};
  }
  if (!first.empty() && first[0] == '-') {
    // The only options before a command are petune's own.
    const std::string name = first.substr(0, first.find('='));
    if (name == "-h" || name == "--help" || name == "--version") {
      return args;
    }
    std::cerr << "petune: unknown option '" << name << "'";
    const std::string bare = name.substr(name.find_first_not_of('-'));
    const std::vector<std::string> nearest = NearestNames(bare, CommandNames(app));
    if (!nearest.empty()) {
      std::cerr << "; did you mean the command " << Alternatives(nearest) << "?\n";
    } else {
      std::cerr << "; options go after the command (petune CMD --help), petune's own are --help "
                   "and --version\n";
    }
    return std::nullopt;
  }
  if (!IsCommand(app, first)) {
    UnknownCommand(app, first);
    return std::nullopt;
  }
  return args;
}

std::string UnexpectedArgumentsMessage(const CLI::App& command,
                                       const std::vector<std::string>& extras) {
  std::vector<std::string> options;
  for (const CLI::Option* option : command.get_options()) {
    if (option->get_group().empty()) continue;
    for (const std::string& name : option->get_lnames()) options.push_back("--" + name);
  }
  std::string message;
  for (const std::string& extra : extras) {
    if (!message.empty()) message += "; ";
    if (extra.size() > 1 && extra[0] == '-') {
      const std::string name = extra.substr(0, extra.find('='));
      message += "unknown option '" + name + "' for '" + command.get_name() + "'";
      const std::vector<std::string> nearest = NearestNames(name, options);
      if (!nearest.empty()) message += " (did you mean " + Alternatives(nearest) + "?)";
    } else {
      message += "unexpected argument '" + extra + "' for '" + command.get_name() + "'";
    }
  }
  return message + " (petune " + command.get_name() + " --help)";
}

}  // namespace petune::cli
