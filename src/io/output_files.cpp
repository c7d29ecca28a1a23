#include "keepout/io/output_files.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "keepout/io/loader.hpp"

namespace keepout {

namespace fs = std::filesystem;

namespace {

// The temporary beside a target: the same directory, so that the rename
// is atomic.
std::string temporary(const std::string& target) { return target + ".tmp"; }

// Whether a file can be created in the existing directory d: make and
// remove a probe. (access(W_OK) says yes to root on a read-only mount.)
std::string cannotCreateIn(const fs::path& d) {
  std::string probe = (d / ".keepout-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

}  // namespace

OutputFiles OutputFiles::prepare(const std::string& option, const std::string& dir, std::vector<std::string> names) {
  const auto fail = [&](const std::string& what) {
    throw ScenarioError(fmt::format("{} {}: {}", option, dir, what));
  };
  OutputFiles out;
  out.dir_ = dir.empty() ? "." : dir;
  std::error_code ec;
  fs::path existing = out.dir_;
  while (!fs::exists(existing, ec)) {
    if (ec) fail(fmt::format("cannot inspect {}: {}", existing.string(), ec.message()));
    if (existing == ".") fail("the current directory no longer exists");
    out.missing_.push_back(existing.string());
    const fs::path up = existing.parent_path();
    existing = up.empty() || up == existing ? fs::path(".") : up;
  }
  if (!fs::is_directory(existing, ec))
    fail(existing == fs::path(out.dir_) ? "is a file, not a directory: choose a directory"
                                        : fmt::format("{} is a file, so the directory cannot be made there",
                                                      existing.string()));
  if (const std::string why = cannotCreateIn(existing); !why.empty())
    fail(fmt::format("cannot write in {}: {}", existing.string(), why));
  for (const std::string& n : names)
    if (fs::is_directory(out.path(n), ec))
      fail(fmt::format("{} is a directory, where the command writes a file: remove it or choose another "
                       "directory",
                       out.path(n)));
  out.names_ = std::move(names);
  out.written_.assign(out.names_.size(), false);
  return out;
}

std::string OutputFiles::path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

void OutputFiles::write(const std::string& name, const std::string& text) {
  std::size_t i = 0;
  while (i < names_.size() && names_[i] != name) ++i;
  if (i == names_.size()) throw std::logic_error("OutputFiles::write: " + name + " was not prepared");
  fs::create_directories(dir_);
  const std::string tmp = temporary(path(name));
  std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error("cannot write " + tmp);
  written_[i] = true;  // from here the temporary may exist, so abandon() removes it
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  f.flush();
  if (!f) throw std::runtime_error("write failed: " + tmp);
}

void OutputFiles::commit() {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (!written_[i]) throw std::logic_error("OutputFiles::commit: " + names_[i] + " was not written");
  for (std::size_t i = 0; i < names_.size(); ++i) {
    std::error_code ec;
    fs::rename(temporary(path(names_[i])), path(names_[i]), ec);
    if (ec) throw std::runtime_error(fmt::format("cannot rename {} to {}: {}", temporary(path(names_[i])),
                                                 path(names_[i]), ec.message()));
    written_[i] = false;  // in place: no longer a temporary to remove
  }
  committed_ = true;
}

void OutputFiles::abandon() noexcept {
  std::error_code ec;
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (written_[i]) fs::remove(temporary(path(names_[i])), ec);
  if (committed_) return;
  for (const std::string& d : missing_) fs::remove(d, ec);  // only when empty; deepest first
}

OutputFiles::OutputFiles(OutputFiles&& other) noexcept
    : dir_(std::move(other.dir_)),
      names_(std::move(other.names_)),
      written_(std::move(other.written_)),
      missing_(std::move(other.missing_)),
      committed_(other.committed_) {
  other.names_.clear();
  other.written_.clear();
  other.missing_.clear();
  other.committed_ = true;
}

OutputFiles::~OutputFiles() { abandon(); }

}  // namespace keepout
