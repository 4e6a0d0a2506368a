// End-to-end: what petune says to a mistyped command line, and the bash
// completion script and man page generated at build time, checked against
// the commands and options that `petune --help` (CLI11's own formatter)
// lists.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "capture.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kExample = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";

Output Petune(const std::string& args) {
  return Capture(std::string(PETUNE_EXE) + " " + args + " 2>&1");
}
Output Stdout(const std::string& args) {
  return Capture(std::string(PETUNE_EXE) + " " + args + " 2>/dev/null");
}

size_t Lines(const std::string& text) { return std::count(text.begin(), text.end(), '\n'); }

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The lines of `help` after the line `heading` up to the next blank line.
std::vector<std::string> Section(const std::string& help, const std::string& heading) {
  std::istringstream in(help);
  std::string line;
  std::vector<std::string> lines;
  bool inside = false;
  while (std::getline(in, line)) {
    if (inside && line.empty()) break;
    if (inside) lines.push_back(line);
    if (line == heading) inside = true;
  }
  return lines;
}

// The commands `petune --help` lists.
std::vector<std::string> HelpCommands() {
  std::vector<std::string> commands;
  for (const std::string& line : Section(Stdout("--help").out, "Subcommands:")) {
    std::istringstream words(line);
    std::string name;
    words >> name;
    commands.push_back(name);
  }
  return commands;
}

// The option names (-h, --help, --set, ...) `petune COMMAND --help` lists.
std::set<std::string> HelpOptions(const std::string& command) {
  std::set<std::string> options;
  for (const std::string& line : Section(Stdout(command + " --help").out, "Options:")) {
    if (line.rfind("  -", 0) != 0) continue;  // a wrapped description
    std::istringstream words(line);
    std::string names;
    words >> names;  // "-h,--help" or "--set"
    std::istringstream list(names);
    std::string name;
    while (std::getline(list, name, ',')) options.insert(name);
  }
  return options;
}

TEST(CliUsage, HelpListsTheCommands) {
  const std::vector<std::string> commands = HelpCommands();
  EXPECT_GE(commands.size(), 8u);
  for (const char* command : {"check", "simulate", "tune", "pareto", "plot"}) {
    EXPECT_NE(std::find(commands.begin(), commands.end(), command), commands.end()) << command;
  }
}

TEST(CliUsage, AnUnknownCommandGetsTheNearestOne) {
  Output o = Petune("simulat x.json");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_EQ(Lines(o.out), 1u) << o.out;
  EXPECT_TRUE(Contains(o.out, "unknown command 'simulat'; did you mean 'simulate'?")) << o.out;
  o = Petune("tnue");  // a transposition
  EXPECT_EQ(o.status, 2);
  EXPECT_TRUE(Contains(o.out, "did you mean 'tune'?")) << o.out;
  // Nothing near: no guess, the list of commands.
  o = Petune("frobnicate");
  EXPECT_EQ(o.status, 2);
  EXPECT_FALSE(Contains(o.out, "did you mean")) << o.out;
  for (const std::string& command : HelpCommands()) EXPECT_TRUE(Contains(o.out, command)) << o.out;
  // No command at all.
  o = Petune("");
  EXPECT_EQ(o.status, 2);
  EXPECT_TRUE(Contains(o.out, "simulate")) << o.out;
}

TEST(CliUsage, HelpCommandPrintsTheHelp) {
  Output o = Stdout("help");
  EXPECT_EQ(o.status, 0);
  EXPECT_EQ(o.out, Stdout("--help").out);
  o = Stdout("help simulate");
  EXPECT_EQ(o.status, 0);
  EXPECT_EQ(o.out, Stdout("simulate --help").out);
  EXPECT_TRUE(Contains(o.out, "--tol")) << o.out;
  o = Petune("help simulat");
  EXPECT_EQ(o.status, 2);
  EXPECT_TRUE(Contains(o.out, "did you mean 'simulate'?")) << o.out;
}

TEST(CliUsage, AnUnknownOptionIsNamed) {
  Output o = Petune("--bogus");
  EXPECT_EQ(o.status, 2);
  EXPECT_EQ(Lines(o.out), 1u) << o.out;
  EXPECT_TRUE(Contains(o.out, "unknown option '--bogus'")) << o.out;
  o = Petune("--simulate " + kExample);  // a command written as an option
  EXPECT_EQ(o.status, 2);
  EXPECT_TRUE(Contains(o.out, "did you mean the command 'simulate'?")) << o.out;
  // A command's option, mistyped, with or without the required argument.
  for (const std::string& line :
       {"simulate " + kExample + " --jsno", std::string("simulate --jsno")}) {
    o = Petune(line);
    EXPECT_EQ(o.status, 2) << line;
    EXPECT_EQ(Lines(o.out), 1u) << o.out;
    EXPECT_TRUE(Contains(o.out, "unknown option '--jsno' for 'simulate' (did you mean '--json'?)"))
        << o.out;
  }
}

// ------------------------------------------------------------ completion

// The words bash completion offers for the command line `words` (the last
// word being completed), run in `cwd`.
std::vector<std::string> Complete(const std::vector<std::string>& words,
                                  const fs::path& cwd = fs::temp_directory_path()) {
  std::string array;
  for (const std::string& w : words) array += " '" + w + "'";
  const fs::path script =
      fs::temp_directory_path() / ("petune_complete_" + std::to_string(::getpid()) + ".sh");
  std::ofstream(script) << "source '" << PETUNE_BASH_COMPLETION << "'\n"
                        << "COMP_WORDS=(" << array << ")\n"
                        << "COMP_CWORD=" << words.size() - 1 << "\n"
                        << "_petune\n"
                        << "printf '%s\\n' \"${COMPREPLY[@]}\"\n";
  const Output o = Capture("cd '" + cwd.string() + "' && bash --norc --noprofile '" +
                           script.string() + "' 2>&1");
  fs::remove(script);
  EXPECT_EQ(o.status, 0) << o.out;
  std::vector<std::string> replies;
  std::istringstream lines(o.out);
  std::string line;
  while (std::getline(lines, line)) {
    if (!line.empty()) replies.push_back(line);
  }
  std::sort(replies.begin(), replies.end());
  return replies;
}

TEST(CliCompletion, IsRegisteredForPetune) {
  const Output o = Capture("bash --norc --noprofile -c \"source '" +
                           std::string(PETUNE_BASH_COMPLETION) + "' && complete -p petune\" 2>&1");
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(o.out, "complete -F _petune petune\n");
}

TEST(CliCompletion, CompletesCommands) {
  EXPECT_EQ(Complete({"petune", "sim"}), std::vector<std::string>{"simulate"});
  EXPECT_EQ(Complete({"petune", "help", "pl"}), std::vector<std::string>{"plot"});
  std::vector<std::string> expected = HelpCommands();
  expected.push_back("help");
  for (const char* option : {"-h", "--help", "--version"}) expected.push_back(option);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(Complete({"petune", ""}), expected);
}

TEST(CliCompletion, CompletesEachCommandsOptions) {
  for (const std::string& command : HelpCommands()) {
    const std::set<std::string> help = HelpOptions(command);
    ASSERT_FALSE(help.empty()) << command;
    const std::vector<std::string> dash = Complete({"petune", command, "-"});
    EXPECT_EQ(std::set<std::string>(dash.begin(), dash.end()), help) << command;
  }
  EXPECT_EQ(Complete({"petune", "simulate", "x.json", "--j"}), std::vector<std::string>{"--json"});
  // Fixed choices, and no file names for a NAME=VALUE.
  EXPECT_EQ(Complete({"petune", "plot", "d", "--format", ""}),
            (std::vector<std::string>{"png", "svg"}));
  EXPECT_TRUE(Complete({"petune", "simulate", "x.json", "--set", ""}).empty());
}

TEST(CliCompletion, CompletesFileNamesForArguments) {
  const fs::path dir =
      fs::temp_directory_path() / ("petune_completion_" + std::to_string(::getpid()));
  fs::create_directories(dir / "runs");
  std::ofstream(dir / "problem.json") << "{}\n";
  std::ofstream(dir / "spec.json") << "{}\n";
  EXPECT_EQ(Complete({"petune", "simulate", "pro"}, dir), std::vector<std::string>{"problem.json"});
  EXPECT_EQ(Complete({"petune", "tune", "problem.json", "--spec", "sp"}, dir),
            std::vector<std::string>{"spec.json"});
  EXPECT_EQ(Complete({"petune", "plot", "ru"}, dir), std::vector<std::string>{"runs"});
  fs::remove_all(dir);
}

// -------------------------------------------------------------- man page

bool Have(const std::string& program) {
  return Capture("command -v " + program + " >/dev/null 2>&1").status == 0;
}

TEST(CliManPage, FormatsWithoutWarnings) {
  if (!Have("groff")) GTEST_SKIP() << "groff not installed";
  // -ww: all warnings; -z: no output but the diagnostics.
  Output o =
      Capture("LC_ALL=C.UTF-8 groff -k -man -ww -z '" + std::string(PETUNE_MAN_PAGE) + "' 2>&1");
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(o.out, "") << o.out;
  if (!Have("man")) return;
  o = Capture("LC_ALL=C.UTF-8 MANWIDTH=100 man --warnings -l '" + std::string(PETUNE_MAN_PAGE) +
              "' 2>&1 >/dev/null");
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(o.out, "") << o.out;
}

TEST(CliManPage, DocumentsEveryCommandAndOption) {
  if (!Have("groff")) GTEST_SKIP() << "groff not installed";
  // Plain text, long lines, no hyphenation: each name whole on one line.
  const Output o = Capture("LC_ALL=C.UTF-8 groff -k -man -rLL=300n -rHY=0 -Tascii -P-cbu '" +
                           std::string(PETUNE_MAN_PAGE) + "' 2>&1");
  ASSERT_EQ(o.status, 0) << o.out;
  const std::string& text = o.out;
  EXPECT_TRUE(Contains(text, "PETUNE(1)")) << text.substr(0, 200);
  for (const char* section : {"NAME", "SYNOPSIS", "COMMANDS", "EXIT STATUS"}) {
    EXPECT_TRUE(Contains(text, std::string("\n") + section + "\n")) << section;
  }
  for (const std::string& command : HelpCommands()) {
    // The command's synopsis, then each of its options, in its section.
    const size_t start = text.find("petune " + command + " ");
    ASSERT_NE(start, std::string::npos) << command;
    const size_t end = text.find("\n   petune ", start + 1);
    const std::string section = text.substr(start, end - start);
    for (const std::string& option : HelpOptions(command)) {
      EXPECT_TRUE(Contains(section, option + " ") || Contains(section, option + ",") ||
                  Contains(section, option + "\n"))
          << command << " " << option;
    }
  }
}

}  // namespace
