// Reading untrusted input files, and quoting untrusted names in messages. The map loaders and the
// scene loaders (with every file a scene refers to) read through here, so each input gets the
// same rules: a regular file (never a FIFO, which would block, nor a device such as /dev/zero,
// which never ends), of bounded size, read whole before any parser sees it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace envlight {

// `s` with every control character (bytes < 0x20 and 0x7f) written as \xNN, so that a name
// taken from a file or the command line keeps a message on one printable line and cannot
// send escape codes to a terminal.
std::string printable(const std::string& s);

// ".exr" / ".obj" / ... of a path, lower case ("" without one): how every loader and writer
// picks a format.
std::string lowerExtension(const std::string& path);

// The whole of `path`: 1 to maxBytes bytes of a regular file (symlinks followed). Opened without
// blocking and checked again after opening (a file swapped for a FIFO meanwhile is refused).
// Throws InputError "<printable name>: <cause>": no such file, is a directory, not a regular
// file (a FIFO, a device, ...), cannot open the file (...), empty file, file of N bytes is
// larger than the limit of M bytes, read error. `name` is what the message calls the file
// (usually `path`); `kind` completes "is a directory, not <kind>" (e.g. "an image file").
std::vector<uint8_t> readRegularFile(const std::string& path, uint64_t maxBytes, const std::string& name,
                                     const char* kind);

}  // namespace envlight
