// Internal to petune's own targets, not installed (docs/library.md).
// Writing output files so that a reader never sees half of one: the text goes
// to a temporary file beside the target (same directory, so the same file
// system), is flushed to disk and renamed over the target. A run killed at
// any moment leaves either the previous file or the complete new one.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace petune::io {

// The temporaries are named PATH + kTemporarySuffix + six random characters
// (a killed run's leftovers are recognised by it: RemoveStaleTemporaries).
inline constexpr const char* kTemporarySuffix = ".tmp-";

// Throws petune::Error naming `what` when `bytes` of JSON exceed
// kMaxJsonFileBytes (what petune writes, it reads back). WriteFileAtomically
// checks every *.json file it writes.
void CheckJsonSize(const std::string& what, std::size_t bytes);

// Throws petune::Error naming the file and the system's reason.
void WriteFileAtomically(const std::string& path, std::string_view contents);

// The same for a file written as a stream (`write` fills it; the text is
// kept in memory until the rename).
void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace petune::io
