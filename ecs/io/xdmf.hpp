// XDMF description of a run.h5 so that ParaView (both its XDMF 2 and XDMF 3 readers) and VisIt open it
// directly (docs/pairs-format.md).
#pragma once
#include <stdexcept>
#include <string>

namespace densus {

struct XdmfError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reads h5_path (read-only) and writes xdmf_path and its index xdmf_index_path(xdmf_path): a temporal
// collection "particles" (one Polyvertex grid per particle frame: radius, velocity, angular velocity, force,
// id, body) and, if the run has /pairs frames with line geometry, a temporal collection "pairs" (one Polyline
// grid of 2-node segments per frame: gap, normal, forces, v_n, v_t, torques, contact, ids as cell data).
// Every DataItem is a whole dataset with its own dimensions: the /pairs columns of run.h5 itself; each
// particle frame as a virtual dataset of the index that maps that frame of run.h5 (no copy); the
// connectivity; and the line ends (x_i, x_i + branch per row), taken from the frame's `segment` (2P x 3)
// when it has one, else computed into the index from position_i and branch. Frames with neither are
// skipped (the count is returned). Files are referenced by paths relative to xdmf_path, so the three files
// move together. Both are written to a temporary and renamed, so a failure never leaves a half-written
// file. Throws XdmfError naming the file and the dataset on bad input.
struct XdmfStats {
  int particle_frames = 0;
  int pair_frames = 0;
  int pair_frames_skipped = 0;  // /pairs frames without segment or position_i
};
XdmfStats write_xdmf(const std::string& h5_path, const std::string& xdmf_path);
// The index beside an XDMF file: xdmf_path + ".h5" (run.xdmf.h5).
std::string xdmf_index_path(const std::string& xdmf_path);

}  // namespace densus
