#pragma once
// Which code a program is: the release version, and the code identity that stored results are keyed
// by (README "Results that know their code"). Both are generated at build time into one small
// source (code_identity.cmake), so that a new identity recompiles that file alone.
#include <string>
#include <string_view>

namespace pipeflow {

// The release, e.g. "0.1.0": the project's VERSION in the top CMakeLists.txt.
std::string_view release_version();
// The release, "+" and 16 hex digits of a SHA-256 over the sources that compute a trajectory or shape
// the stored result, the compiler and its flags, e.g. "0.1.0+1a2b3c4d5e6f7a8b": it changes whenever a
// trajectory could. It is part of the scene hash that decides reuse, stored with every job and in
// every run file, and a job runs only on a worker of the job's identity.
std::string_view code_identity();

// What --version prints for a program, e.g. "pipeflow-worker 0.1.0 (code 0.1.0+1a2b3c4d5e6f7a8b)".
inline std::string version_text(std::string_view program) {
  return std::string(program) + " " + std::string(release_version()) + " (code " + std::string(code_identity()) + ")";
}

}  // namespace pipeflow
