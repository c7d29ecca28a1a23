#pragma once
// A command's output files, written as one set, so that a failure leaves
// nothing half-done (docs/scenario.md, "Limits").

#include <string>
#include <vector>

namespace keepout {

/// The files a command writes into one directory.
///   prepare()  checks, before any work, that the directory can hold them;
///   write()    puts a file's text in a temporary beside its target;
///   commit()   renames every temporary into place, once all are written.
/// Until commit() succeeds, the destructor removes the temporaries and the
/// directories that prepare() found missing (when they are left empty).
class OutputFiles {
 public:
  /// Throws ScenarioError (exit 2) naming `option` (e.g. "--out") and dir
  /// when dir, or the nearest of its parents that exists, is not a writable
  /// directory, or when one of the targets dir/name is a directory. Creates
  /// nothing: a probe file in the directory is made and removed.
  static OutputFiles prepare(const std::string& option, const std::string& dir, std::vector<std::string> names);

  /// Writes text to the temporary of `name` (one of prepare's names),
  /// creating the directory when needed. Throws std::runtime_error on I/O failure.
  void write(const std::string& name, const std::string& text);
  /// Renames the temporaries into place. Every name must have been written.
  void commit();

  OutputFiles(OutputFiles&& other) noexcept;
  OutputFiles& operator=(OutputFiles&&) = delete;
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;
  ~OutputFiles();

 private:
  OutputFiles() = default;
  std::string path(const std::string& name) const;
  void abandon() noexcept;

  std::string dir_;
  std::vector<std::string> names_;
  std::vector<bool> written_;
  std::vector<std::string> missing_;  // directories prepare() did not find, deepest first
  bool committed_ = false;
};

}  // namespace keepout
