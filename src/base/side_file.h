// base/side_file.h: the one rule by which a reader finds a file that a mesh
// file names, its side files: an OBJ's MTL libraries and an MTL's texture
// maps (map_Kd), a glTF file's buffers and images. Every reader that opens
// such a file calls side_file_path (a file name, as OBJ and MTL give them)
// or side_file_uri (a URI reference, as glTF gives them) and opens the
// `file` it returns; docs/robustness.md ("Side files") states the rule.
// Internal.
//
// The rule:
//   - the name is a relative path: an absolute path ("/etc/passwd") and a
//     URI with a scheme ("file:", "http:", "C:") are refused, and so is a
//     NUL byte; a URI is percent-decoded first (RFC 3986 2.1), and a '/'
//     encoded as %2F is refused (a file name holds no '/', so the URI names
//     no file; "..%2Fx.bin" is not "../x.bin");
//   - it is resolved against the folder of the mesh file as its path was
//     given (glTF 2.0 spec, "URIs": relative to the glTF file; the OBJ and
//     MTL convention likewise);
//   - unless `outside` (LoadLimits::read_outside_folder, the CLI's
//     --read-outside-folder), the file must lie in that folder or below it,
//     both as written ("../x.bin" is refused) and after every symbolic link
//     is followed (a link that leads out of the folder is refused), so that
//     a service that bakes uploaded files reads nothing but the upload;
//     with `outside`, a relative path may lead anywhere.
// Whether the file is a regular file is the reader's check when it opens it
// (file_data.h).
#pragma once

#include <string>
#include <string_view>

namespace litbake::detail {

// The file the relative path `name` names beside the mesh file `mesh_path`:
// "" and `file` set (the path to open), or why not, a phrase to follow the
// name in a message ("is outside the mesh file's folder (...)").
std::string side_file_path(const std::string& mesh_path, std::string_view name, bool outside, std::string& file);

// The same for a URI reference: a scheme refused, then percent-decoded
// (malformed escapes, NUL and %2F refused), then side_file_path.
std::string side_file_uri(const std::string& mesh_path, std::string_view uri, bool outside, std::string& file);

// A URI with a scheme (RFC 3986 3.1: ALPHA *(ALPHA / DIGIT / "+" / "-" / ".") ":").
bool has_uri_scheme(std::string_view uri);

}  // namespace litbake::detail
