#pragma once
// An XDMF description of a run file, so that ParaView opens a run as it is: NAME.xdmf2 beside NAME.h5.
// It names NAME.h5 by its file name alone, so that the pair can be moved together. The grains'
// snapshots stay in the run file: each time step is a hyperslab of its [T,N,3] datasets. The XDMF
// holds only what the run file has as a scalar or not at all: the radii per particle and the wall's
// surface.
//
// XDMF 2, named .xdmf2: ParaView (5.11) opens .xdmf with its Xdmf3 reader, whose VTK side skips every
// hyperslab (it asks a hyperslab's number type before reading it, and there is none until then), so
// the grains would come out empty; .xdmf2 is its XDMF 2 reader's alone, which reads all of it.
#include <filesystem>
#include <optional>
#include <ostream>

namespace pipeflow::runfile {

// NAME.xdmf2 for NAME.h5 (or NAME.anything).
std::filesystem::path xdmf_path_for(const std::filesystem::path& run_file);

// Writes xdmf_path_for(run_file) from what the run file holds and returns its path. Throws RunFileError
// when run_file is not a pipeflow run file of a known version or its XDMF would replace it, and
// std::runtime_error when the XDMF cannot be written.
std::filesystem::path write_xdmf(const std::filesystem::path& run_file);

// write_xdmf for a run file just written (by a run, or downloaded). The run file is the result and its
// XDMF only a view of it: a failure is a note on `notes`, and nothing is returned.
std::optional<std::filesystem::path> write_xdmf_beside(const std::filesystem::path& run_file, std::ostream& notes);

}  // namespace pipeflow::runfile
