#pragma once
// The version marks of a pipeflow run file, shared by its writer and reader.

namespace pipeflow::runfile {

// The H5MD specification the layout follows (h5md/version).
inline constexpr int kH5mdVersion[2] = {1, 1};
// pipeflow's own layout on top of H5MD (attribute kFormatVersionAttribute of the root group). Raise it
// whenever a reader of the old layout would misread the new one.
inline constexpr int kRunFileFormatVersion = 1;
inline constexpr const char* kFormatVersionAttribute = "pipeflow_format_version";

}  // namespace pipeflow::runfile
