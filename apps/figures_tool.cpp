#include "figures_tool.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace keepout::cli {

namespace {

bool holdsPackage(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(dir / "keepout" / "plot.py", ec);
}

std::filesystem::path executableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

}  // namespace

FiguresTool locateFiguresTool() {
  FiguresTool t;
  const char* py = std::getenv("KEEPOUT_PYTHON");
  t.python = py && *py ? py : "/usr/bin/python3";
  if (const char* env = std::getenv("KEEPOUT_PYTHONPATH"); env && *env) {
    t.pythonpath = env;
  } else if (const std::filesystem::path exe = executableDir(); !exe.empty()) {
    for (const std::filesystem::path& dir : {exe / "python", exe / KEEPOUT_PYTHON_REL_INSTALL})
      if (holdsPackage(dir)) {
        t.pythonpath = dir.lexically_normal().string();
        break;
      }
  }
  if (!t.pythonpath.empty()) {
    std::string path = t.pythonpath;
    if (const char* old = std::getenv("PYTHONPATH"); old && *old) path += std::string(":") + old;
    setenv("PYTHONPATH", path.c_str(), 1);
  }
  return t;
}

}  // namespace keepout::cli
