#pragma once
// Where the figures tool (the Python module keepout.plot) lives, for
// `keepout plot` and `keepout compare`. No build-tree path is compiled in:
//   1. $KEEPOUT_PYTHONPATH, if set: the directory that holds the keepout
//      package (documented in docs/figures.md);
//   2. <directory of this executable>/python: the build tree's layout;
//   3. <directory of this executable>/KEEPOUT_PYTHON_REL_INSTALL: where
//      `cmake --install` puts the package, relative to the installed program.
// The interpreter is $KEEPOUT_PYTHON, else Debian's /usr/bin/python3.

#include <string>

namespace keepout::cli {

struct FiguresTool {
  std::string python;      // the interpreter
  std::string pythonpath;  // a directory holding keepout/plot.py, or "" if none was found
};

/// Finds the tool as above and prepends its directory to $PYTHONPATH of this
/// process, so that `python -m keepout.plot` run from here imports it.
FiguresTool locateFiguresTool();

}  // namespace keepout::cli
