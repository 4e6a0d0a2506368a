#include "common.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>

#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::cli {

namespace {
volatile std::sig_atomic_t g_interrupted = 0;  // the CLI's only global: set by SIGINT
extern "C" void OnSigint(int) { g_interrupted = 1; }
}  // namespace

SigintScope::SigintScope() {
  g_interrupted = 0;
  previous_ = std::signal(SIGINT, OnSigint);
}
SigintScope::~SigintScope() { std::signal(SIGINT, previous_); }
bool SigintScope::Interrupted() { return g_interrupted != 0; }

std::string FormatClock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  char buffer[32];
  const long t = static_cast<long>(seconds + 0.5);
  std::snprintf(buffer, sizeof buffer, "%02ld:%02ld", t / 60, t % 60);
  return buffer;
}

void AddProblemArgs(CLI::App* command, ProblemArgs* args) {
  command->add_option("PROBLEM", args->file, "Problem file (JSON, see README)")->required();
  command
      ->add_option("--set", args->sets,
                   "Override a parameter, NAME=VALUE (VALUE is JSON; repeatable), e.g. "
                   "--set iota_S=1 --set sigma.3=0.5 --set K=[[-6,-4]]")
      ->type_name("NAME=VALUE")
      ->take_all()
      ->allow_extra_args(false);
}

void AddSearchArgs(CLI::App* command, SearchArgs* args, const std::string& spec_help) {
  AddProblemArgs(command, &args->problem);
  command->add_option("--spec", args->spec, spec_help)->required();
  command->add_option("--out", args->out, "Output directory")->required();
  command->add_option("--threads", args->threads, "Worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--seed", args->seed, "Override the spec's seed")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--resume", args->resume, "Continue the journal DIR/run.sqlite");
}

std::filesystem::path CreateOutputDirectory(const std::string& dir, const std::string& option) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(option, "cannot create " + dir + ": " + ec.message());
  return std::filesystem::path(dir);
}

void WriteTextFile(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file);
  if (!out) throw Error("cannot write " + file.string());
  out << text;
  out.close();
  if (!out) throw Error("error while writing " + file.string());
}

Problem LoadProblem(const ProblemArgs& args) {
  nlohmann::json document = io::ReadJsonFile(args.file);
  for (const std::string& assignment : args.sets) io::ApplyOverride(document, assignment);
  return io::ParseProblem(document);
}

int RunGuarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << "petune: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const Error& e) {
    std::cerr << "petune: " << e.what() << "\n";
    return kExitFailed;
  } catch (const std::exception& e) {
    std::cerr << "petune: internal error: " << e.what() << "\n";
    return kExitFailed;
  }
}

}  // namespace petune::cli
