#include "sprintsim/core/output_guard.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim {

bool find_file_id(const std::string& path, FileId* id) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return false;
  id->device = static_cast<std::uint64_t>(st.st_dev);
  id->inode = static_cast<std::uint64_t>(st.st_ino);
  return true;
}

void OutputGuard::add_input(const std::string& path, const std::string& what) {
  FileId id;
  if (find_file_id(path, &id)) inputs_.push_back({id, path, what, FileId{}, false, ""});
}

void OutputGuard::check_output(const std::string& output, const std::string& option) {
  if (output.empty()) return;
  struct stat link {};
  if (::lstat(output.c_str(), &link) == 0 && S_ISLNK(link.st_mode))
    throw InputError(output + ": " + option + " is a symbolic link; refusing to replace it (the link or the file it "
                     "points to may be another input), choose another " + option);
  FileId id;
  if (find_file_id(output, &id)) {
    for (const auto& in : inputs_)
      if (in.id == id)
        throw InputError(output + ": output would overwrite an input file (" + option + " is the same file as " +
                         in.what + " " + in.path + "); choose another " + option);
    for (const auto& out : outputs_)
      if (out.id == id)
        throw InputError(output + ": " + option + " is the same file as " + out.what + " " + out.path +
                         "; expected two different files");
    check_replaceable(output);
    outputs_.push_back({id, output, option, FileId{}, false, ""});
    return;
  }
  // Not there yet: two outputs are the same file when their folders are and their names too.
  const auto slash = output.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : slash == 0 ? "/" : output.substr(0, slash);
  const std::string name = output.substr(slash == std::string::npos ? 0 : slash + 1);
  FileId folder_id;
  const bool have_folder = find_file_id(folder, &folder_id);
  check_writable_folder(folder, output, option);
  for (const auto& out : outputs_)
    if (out.path == output || (have_folder && out.folder_known && out.folder == folder_id && out.name == name))
      throw InputError(output + ": " + option + " is the same file as " + out.what + " " + out.path +
                       "; expected two different files");
  outputs_.push_back({FileId{}, output, option, folder_id, have_folder, name});
}

void check_writable_folder(const std::string& folder, const std::string& output, const std::string& option) {
  struct stat st {};
  if (::stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw InputError(output + ": " + option + " names a file in " + folder +
                     ", which is not a folder; expected an existing folder (create it first)");
  // No write bit at all is read-only too, also for a user (root) whom access() lets write.
  if (::access(folder.c_str(), W_OK) != 0 || (st.st_mode & 0222) == 0)
    throw InputError(output + ": " + option + " names a file in the read-only folder " + folder +
                     ", expected a folder you can write to");
}

void check_folder_writable(const std::string& dir, const std::string& what) {
  // The folder itself, or the nearest existing folder it would be created in.
  std::string at = dir.empty() ? "." : dir;
  struct stat st {};
  while (::stat(at.c_str(), &st) != 0) {
    const auto slash = at.find_last_of('/', at.size() > 1 ? at.size() - 2 : 0);
    at = slash == std::string::npos ? "." : slash == 0 ? "/" : at.substr(0, slash);
  }
  if (!S_ISDIR(st.st_mode)) throw InputError(dir + ": " + what + ": " + at + " is not a folder, expected a folder to write in");
  if (::access(at.c_str(), W_OK) != 0 || (st.st_mode & 0222) == 0)
    throw InputError(dir + ": " + what + ": " + (at == dir ? std::string("the folder") : "its folder " + at) +
                     " is read-only, expected a folder you can write to");
}

void check_replaceable(const std::string& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return;
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected a file to write");
  if (!S_ISREG(st.st_mode))
    throw InputError(path + ": is not a regular file (a FIFO, socket or device), expected a file to write");
  // No write permission bit at all is read-only too, also for a user (root) whom access() lets write.
  if (::access(path.c_str(), W_OK) != 0 || (st.st_mode & 0222) == 0)
    throw InputError(path + ": the file is read-only; refusing to replace it (make it writable or choose another "
                            "output)");
}

void check_path_component(const std::string& name, const std::string& what) {
  auto fail = [&](const std::string& why) {
    throw InputError(what + ": " + text::quote_token(name) + " " + why +
                     ", expected a plain file name (letters, digits, '_', '-', '.')");
  };
  // Outputs append suffixes ("_kinematics_experimental.mot") to the name; file names end at 255 bytes.
  constexpr size_t kMaxName = 128;
  if (name.size() > kMaxName)
    throw InputError(what + ": a name of " + std::to_string(name.size()) + " characters, expected at most " +
                     std::to_string(kMaxName) + " (it becomes part of file names)");
  if (name.empty()) fail("is empty");
  if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos) fail("contains a path separator");
  if (name == "." || name.find("..") != std::string::npos) fail("contains '..' or is '.'");
  for (char c : name)
    if (std::iscntrl(static_cast<unsigned char>(c))) fail("contains a control character");
}

void check_input_file(const std::string& path, const std::string& what) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return;
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected the " + what);
  if (!S_ISREG(st.st_mode))
    throw InputError(path + ": is not a regular file (a FIFO, socket or device), expected the " + what);
  if (static_cast<std::uint64_t>(st.st_size) > text::kMaxInputFileBytes)
    throw InputError(path + ": the " + what + " has " + std::to_string(st.st_size) + " bytes, expected at most " +
                     std::to_string(text::kMaxInputFileBytes) + " (2 GiB)");
}

bool is_inside_folder(const std::string& path, const std::string& folder) {
  FileId target;
  if (path.empty() || !find_file_id(folder, &target)) return false;
  std::error_code ec;
  std::filesystem::path p = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  if (ec) return false;
  // Every folder above the input, compared by identity with the output folder.
  for (p = p.parent_path(); !p.empty(); p = p.parent_path()) {
    FileId id;
    if (find_file_id(p.string(), &id) && id == target) return true;
    if (p == p.root_path()) break;
  }
  return false;
}

void check_outside_folder(const std::string& path, const std::string& what, const std::string& folder,
                          const std::string& writer) {
  if (is_inside_folder(path, folder))
    throw InputError(path + ": the " + what + " lies inside the output folder " + folder + ", whose files " + writer +
                     " replaces; expected it outside (or choose another --output)");
}

}  // namespace sprintsim
