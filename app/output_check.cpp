#include "output_check.h"

#include <sys/stat.h>

#include <map>

namespace knotmark::app {

namespace {

namespace fs = std::filesystem;

fs::path resolved(const fs::path& path) {
  std::error_code ec;
  fs::path out = fs::weakly_canonical(path, ec);
  return ec ? fs::absolute(path, ec).lexically_normal() : out;
}

// One name for one file: device and inode when it exists, else its resolved path. The resolved
// path is the one asked: "new/../key" names the key once the batch creates "new".
std::string identity(const fs::path& path) {
  struct stat st {};
  if (::stat(resolved(path).c_str(), &st) == 0) return "inode " + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  return "path " + resolved(path).string();
}

bool inside(const fs::path& path, const fs::path& folder) {
  const fs::path relative = resolved(path).lexically_relative(resolved(folder));
  return !relative.empty() && relative != "." && *relative.begin() != "..";
}

}  // namespace

std::vector<Refusal> refused_outputs(const std::vector<ManifestRow>& rows, const std::vector<ProtectedFile>& files,
                                     const fs::path& output_dir) {
  std::map<std::string, std::string> taken;  // identity -> what the file is
  for (const ProtectedFile& f : files) taken.emplace(identity(f.path), "the " + f.what);
  for (const ManifestRow& r : rows) taken.emplace(identity(r.input), "the input of row " + std::to_string(r.row));
  std::vector<Refusal> refusals;
  for (const ManifestRow& r : rows) {
    const std::string id = identity(r.output);
    const std::string output = "output " + r.output;
    if (const auto it = taken.find(id); it != taken.end())
      refusals.push_back({r.row, output + " is " + it->second});
    else if (!output_dir.empty() && !inside(r.output, output_dir))
      refusals.push_back({r.row, output + " is outside the output folder " + output_dir.string()});
    else
      taken.emplace(id, "the output of row " + std::to_string(r.row));
  }
  return refusals;
}

}  // namespace knotmark::app
