#pragma once
// An XDMF view of a run record's snapshots, for ParaView (or VisIt): XDMF is a small XML file
// that describes arrays held in the HDF5 file, so the view costs no copy of the data.
#include <string>

namespace dem::io {

/// Reads the snapshot list of the RunRecord file `h5_path` and writes `xdmf_path`: a temporal
/// collection with one grid per snapshot (at its simulated time), each a set of points, one per
/// sphere (a Polyvertex cell per point), with point attributes radius (m), speed (m/s) and body.
/// In ParaView: open the file with the "XDMF Reader" (it makes one vertex cell per sphere; the
/// Xdmf3 readers give the points without cells, which Glyph handles alike), apply Glyph with
/// Glyph Type Sphere, Scale Array "radius", Scale Factor 2 (the glyph's unit is its diameter),
/// Glyph Mode "All Points", and colour by speed or body. scripts/render_snapshot.py does this.
/// The HDF5 file is referenced by a path relative to the XDMF file's folder, so the two can be
/// moved together. A snapshot whose time is not later than the previous one's (which a single
/// run's record never has) is left out: viewers cannot show two frames at one time. Walls are
/// not drawn. Throws Hdf5Error for a bad record and
/// std::runtime_error if the XDMF file cannot be written.
void write_xdmf(const std::string& h5_path, const std::string& xdmf_path);

} // namespace dem::io
