#pragma once
// Output files appear whole or not at all: everything hcpp writes goes through a temporary file in
// the destination folder that is renamed over the target only once it is complete.
#include <fstream>
#include <functional>
#include <string>

namespace hcpp::grid {

// Calls `write(temp_path)` to produce the file, then renames it to `path`. On any exception the
// temporary file is removed and the exception propagates; `path` is untouched. Throws InputError
// when the destination folder is missing or not writable. Temporary files of earlier writes of
// the same file whose process is gone are removed first.
void writeAtomically(const std::string& path, const std::function<void(const std::string&)>& write);

// Removes the temporary files writeAtomically left in `folder` when its process died mid-write
// (SIGKILL, or a second Ctrl-C): hidden `.NAME.tmp-PID-N...` files whose process is gone.
// Returns how many it removed; files of a live process are left alone. With `target_name`, only
// the temporary files of that file name.
int removeAbandonedTemporaryFiles(const std::string& folder, const std::string& target_name = "");

// Convenience for text content.
void writeTextAtomically(const std::string& path, const std::string& content);

// Reads a whole text file; throws InputError naming the file when it cannot be read.
std::string readTextFile(const std::string& path);
// The same checks, then the open file, for readers that parse as they read.
std::ifstream openInputFile(const std::string& path);

// True when two paths name the same existing file (so an output would overwrite an input).
bool sameFile(const std::string& a, const std::string& b);

}  // namespace hcpp::grid
