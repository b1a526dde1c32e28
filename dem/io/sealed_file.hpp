#pragma once
// A seal on a file's bytes: one line after them, "\n<tag> <SHA-256 of the bytes>\n". A reader
// checks it before handing anything to a parser, so a flipped byte anywhere is found, and a
// parser that is not hardened against damaged input (HDF5: a failed open of damaged metadata
// can leave library state that hangs at exit) never sees one. HDF5 files take the line after
// their image, which HDF5 and h5py ignore, so a sealed file stays an ordinary HDF5 file.
#include <string>
#include <string_view>

namespace dem::io {

/// `bytes` followed by its seal line.
std::string seal(std::string bytes, std::string_view tag);

/// absent: no seal line of this tag (a file from before seals, or a flip in the tag itself);
/// good: the bytes before it are the sealed ones; bad: they are not.
enum class Seal { absent, good, bad };
Seal check_seal(std::string_view bytes, std::string_view tag);

} // namespace dem::io
