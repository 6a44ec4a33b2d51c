#pragma once
// The one resume rule of hcpp run, compare and sensitivity. A result made earlier stands in for
// a new one only when the book records it under the same name with the same signature (a JSON of
// everything it depends on: options, settings tree, seed, the map's checksum, ...; solve.h's
// solveSignature for a stage that plans), its input files hold what they held when it was made
// (size and content checksum, grid::fileFingerprint), every one of its output files exists, and
// none of them is older than any of its input files (a missing input counts as newer). Anything
// else runs again. Paths, in the signature and among the inputs, compare by the file they name,
// not by how they were typed: `./run/x` is `run/x`, and a file in the book's folder is recorded
// relative to it, so a moved run folder resumes. Library code: it throws and never prints.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hcpp::solve {

class ResumeBook {
 public:
  // The book is the JSON file `path`, read anew on every question. Processes that share one
  // (compare run in parts, one process per map) each add their entries under a lock on its
  // folder and keep the others'. An unreadable book only costs a re-run.
  explicit ResumeBook(std::string path) : path_(std::move(path)) {}

  bool upToDate(const std::string& name, const nlohmann::json& signature,
                const std::vector<std::string>& inputs,
                const std::vector<std::string>& outputs) const;
  // Records `name` as made with `signature` from `inputs` (the same list upToDate is asked
  // with); call it after its outputs are written.
  void done(const std::string& name, const nlohmann::json& signature,
            const std::vector<std::string>& inputs) const;

 private:
  std::string path_;
};

}  // namespace hcpp::solve
