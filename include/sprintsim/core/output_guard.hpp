#pragma once
/// The output guard: bad input never costs the user data. A command lists the files it reads
/// (the inputs, including files named inside other inputs) and checks every file it will write
/// against them before it computes anything. Files are compared by identity (device and inode
/// after following links), so `dir/../dir/./x.mot`, an absolute spelling or a link to an input
/// is recognised. A read-only file is never replaced, and a name that becomes part of an output
/// path (a trial's name) cannot leave its folder.
#include <cstdint>
#include <string>
#include <vector>

namespace sprintsim {

/// A file's identity: st_dev and st_ino after following links.
struct FileId {
  std::uint64_t device = 0, inode = 0;
  bool operator==(const FileId& o) const { return device == o.device && inode == o.inode; }
};

/// The identity of an existing file, or false when `path` names nothing (or a dangling link).
bool find_file_id(const std::string& path, FileId* id);

class OutputGuard {
 public:
  /// Records an input (`what` names it in messages: "--markers", "the GRF data of loads.xml").
  /// An input that does not exist is ignored here (its reader reports it).
  void add_input(const std::string& path, const std::string& what);
  /// Throws InputError when `output` (written for `option`) is one of the inputs or one of the
  /// outputs checked before, or is an existing file that is not writable or not a regular file.
  /// An empty `output` (the option not given) passes.
  void check_output(const std::string& output, const std::string& option);

 private:
  struct Entry {
    FileId id;               ///< of an existing file
    std::string path, what;
    FileId folder;           ///< of a file not there yet: its folder (when that exists) and name
    bool folder_known = false;
    std::string name;
  };
  std::vector<Entry> inputs_, outputs_;
};

/// Throws InputError unless an existing `path` may be replaced: a regular file (not a directory,
/// FIFO or device) that this process may write (access(W_OK)) and that has a write permission bit
/// (so a read-only file is kept even for root). A path that does not exist passes.
void check_replaceable(const std::string& path);
/// Throws InputError unless `dir`, or the nearest existing folder it would be created in, is a
/// folder this process may write with a write permission bit (read-only kept even for root).
/// `what` names it: "output folder (--output)".
///
/// Throws InputError naming `output` and `option` unless `folder` is an existing folder this
/// process may write and that has a write permission bit (read-only kept even for root).
void check_folder_writable(const std::string& dir, const std::string& what);
void check_writable_folder(const std::string& folder, const std::string& output, const std::string& option);

/// Throws InputError unless `name` is usable as one file or folder name inside an output folder:
/// not empty, no '/' or '\\', not "." or "..", no "..", no control characters. `what` names it
/// ("trial.0.name").
void check_path_component(const std::string& name, const std::string& what);

/// Throws InputError when an existing `path` is not a regular file (a directory, FIFO or device)
/// or is larger than 2 GiB, as text::read_file would; `what` names its role ("study file's
/// model"). For inputs a caller passes on to readers it does not own. A path that does not exist
/// passes (its reader reports it).
void check_input_file(const std::string& path, const std::string& what);

/// True when the existing file `path` lies in `folder` or any folder below it (folders compared
/// by identity, links followed). False when either does not exist.
bool is_inside_folder(const std::string& path, const std::string& folder);

/// Throws InputError when the input `path` (its role `what`: "model (--model)") lies inside the
/// output folder `folder` that `writer` ("synth") fills; for commands that replace a whole
/// folder's files under --force.
void check_outside_folder(const std::string& path, const std::string& what, const std::string& folder,
                          const std::string& writer);

}  // namespace sprintsim
