// Reading JSON files (problem files and tuning specs): a regular file of
// bounded size, strict JSON (no repeated keys), every error an InputError
// with the file's line and column.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"
#include "problem_internal.hpp"

namespace petune::io {
namespace {

using namespace internal;  // NOLINT(google-build-using-namespace): this library's own helpers

// 1-based line and column of a 0-based byte offset in `text`.
std::pair<std::size_t, std::size_t> LineAndColumn(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  const auto begin = text.begin();
  const auto line = 1 + static_cast<std::size_t>(std::count(begin, begin + offset, '\n'));
  const std::size_t line_start = offset == 0 ? std::string::npos : text.rfind('\n', offset - 1);
  const std::size_t column = line_start == std::string::npos ? offset + 1 : offset - line_start;
  return {line, column};
}

[[noreturn]] void FailInText(const std::string& file, const std::string& text, std::size_t offset,
                             const std::string& detail) {
  const auto [line, column] = LineAndColumn(text, offset);
  throw InputError("", file + ": line " + std::to_string(line) + ", column " +
                           std::to_string(column) + ": invalid JSON: " + detail);
}

// ---------------------------------------------------------------------------
// Reading files

// The whole of a regular file of at most kMaxJsonFileBytes. Opened without
// blocking and checked with fstat on the open descriptor: a FIFO would block
// the read for ever and /dev/zero would never end.
std::string ReadTextFile(const std::string& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const std::error_code open_error(errno, std::generic_category());
    throw InputError("", "cannot open " + Quoted(file) + ": " + open_error.message());
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat status {};
  if (::fstat(fd, &status) != 0) {
    const std::error_code stat_error(errno, std::generic_category());
    throw InputError("", "cannot read " + Quoted(file) + ": " + stat_error.message());
  }
  if (S_ISDIR(status.st_mode)) {
    throw InputError("", "cannot open " + Quoted(file) + ": Is a directory");
  }
  if (!S_ISREG(status.st_mode)) {
    const char* kind = S_ISFIFO(status.st_mode)   ? "a FIFO"
                       : S_ISCHR(status.st_mode)  ? "a character device"
                       : S_ISBLK(status.st_mode)  ? "a block device"
                       : S_ISSOCK(status.st_mode) ? "a socket"
                                                  : "not a regular file";
    throw InputError(
        "", "cannot read " + Quoted(file) + ": " + kind + " (a JSON file must be a regular file)");
  }
  const auto too_large = [&] {
    return InputError("", "cannot read " + Quoted(file) + ": larger than " +
                              std::to_string(kMaxJsonFileBytes >> 20) + " MiB");
  };
  if (static_cast<std::uintmax_t>(status.st_size) > kMaxJsonFileBytes) throw too_large();
  std::string text(static_cast<std::size_t>(status.st_size), '\0');
  std::size_t size = 0;
  // Until end of file, however the size changes meanwhile (one byte past
  // the cap proves it too large).
  for (;;) {
    if (size == text.size()) {
      if (text.size() > kMaxJsonFileBytes) throw too_large();
      text.resize(std::min<std::size_t>(kMaxJsonFileBytes + 1, 2 * text.size() + 4096));
    }
    const ssize_t got = ::read(fd, text.data() + size, text.size() - size);
    if (got < 0) {
      if (errno == EINTR) continue;
      const std::error_code read_error(errno, std::generic_category());
      throw InputError("", "cannot read " + Quoted(file) + ": " + read_error.message());
    }
    if (got == 0) break;
    size += static_cast<std::size_t>(got);
  }
  if (size > kMaxJsonFileBytes) throw too_large();
  text.resize(size);
  return text;
}

// A parsed JSON document takes about this many times its text in memory
// (measured: 61 MB of problem file, 420 MB peak).
constexpr double kJsonMemoryPerByte = 8.0;

// Under an address-space limit (ulimit -v) a document too large to parse
// is refused before parsing: running out of memory inside the parser ends
// in std::terminate (nlohmann's destructor allocates while it unwinds).
void CheckRoomToParse(const std::string& file, std::size_t bytes) {
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  unsigned long long pages = 0;
  if (FILE* statm = std::fopen("/proc/self/statm", "re")) {
    if (std::fscanf(statm, "%llu", &pages) != 1) pages = 0;
    std::fclose(statm);
  }
  const double used = static_cast<double>(pages) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  const double room = static_cast<double>(limit.rlim_cur) - used;
  const double need = kJsonMemoryPerByte * static_cast<double>(bytes);
  if (need <= room) return;
  const auto mb = [](double b) { return std::to_string(static_cast<long long>(b / 1e6)) + " MB"; };
  throw Error("cannot read " + Quoted(file) + " (" + mb(static_cast<double>(bytes)) +
              "): parsing it needs about " + mb(need) + " of memory and this process may use " +
              mb(std::max(0.0, room)) +
              " more (its address-space limit, ulimit -v); raise the limit or use a smaller file");
}

// Thrown by DuplicateKeyCheck (inside nlohmann's parser), turned into an
// InputError by ReadJsonFile.
struct DuplicateKey {
  std::string path;
};
struct TooDeep {
  std::string path;
};

// A parser callback that fails on the second occurrence of a key in one
// object, naming its path ("system.leader.S", "parameters[2].name"); nlohmann
// itself keeps the last value silently. It also stops a container nested
// deeper than kMaxJsonDepth before it is built.
class DuplicateKeyCheck {
 public:
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (stack_->size() >= kMaxJsonDepth) throw TooDeep{Path()};
        stack_->push_back({event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack_->pop_back();
        Advance();
        break;
      case json::parse_event_t::key: {
        Frame& object = stack_->back();
        object.key = parsed.get<std::string>();
        if (!object.keys.insert(object.key).second) throw DuplicateKey{Path()};
        break;
      }
      case json::parse_event_t::value:
        Advance();
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool array;
    std::size_t index;           // arrays: of the element being read
    std::set<std::string> keys;  // objects: the keys so far
    std::string key;             // objects: of the member being read
  };
  // A value of an array is complete: the next one has the next index.
  void Advance() {
    if (!stack_->empty() && stack_->back().array) ++stack_->back().index;
  }
  std::string Path() const {
    std::string path;
    for (const Frame& frame : *stack_) {
      path = frame.array ? Indexed(path, frame.index) : Join(path, frame.key);
    }
    return path;
  }
  // Shared: nlohmann copies the callback.
  std::shared_ptr<std::vector<Frame>> stack_ = std::make_shared<std::vector<Frame>>();
};

}  // namespace

nlohmann::json ReadJsonFile(const std::string& file) {
  const std::string text = ReadTextFile(file);
  CheckRoomToParse(file, text.size());
  return ParseJsonText(text, file);
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& file) {
  try {
    return json::parse(text, DuplicateKeyCheck());
  } catch (const json::parse_error& error) {
    // error.byte is the 1-based position of the last character read.
    FailInText(file, text, error.byte > 0 ? error.byte - 1 : 0, ExceptionDetail(error.what()));
  } catch (const json::out_of_range& error) {
    // "number overflow parsing '1e999'" carries no position: find the literal.
    const std::string detail = ExceptionDetail(error.what());
    const std::size_t open = detail.find('\'');
    const std::size_t close = detail.rfind('\'');
    if (open != std::string::npos && close > open + 1) {
      const std::size_t offset = text.find(detail.substr(open + 1, close - open - 1));
      if (offset != std::string::npos) FailInText(file, text, offset, detail);
    }
    throw InputError("", file + ": invalid JSON: " + detail);
  } catch (const DuplicateKey& error) {
    Fail(error.path,
         "duplicate key in " + file + " (JSON would keep only the last value silently)");
  } catch (const TooDeep& error) {
    Fail(error.path, "nested deeper than " + std::to_string(kMaxJsonDepth) +
                         " arrays and objects in " + file + " (petune's files nest a few levels)");
  } catch (const json::exception& error) {
    throw InputError("", file + ": invalid JSON: " + ExceptionDetail(error.what()));
  }
}

Problem LoadProblemFile(const std::string& file) { return ParseProblem(ReadJsonFile(file)); }

}  // namespace petune::io
