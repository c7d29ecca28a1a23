// keepout_gen_schema_docs FILE...: rewrites the schema regions of each
// markdown file ("<!-- schema:begin TABLE -->" ... "<!-- schema:end TABLE -->")
// with the tables rendered from the schema (keepout::withSchemaTables).
// `make docs-schema` runs it on docs/scenario.md; tests/test_schema.cpp
// fails when the file is stale.

#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "keepout/io/schema.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: keepout_gen_schema_docs FILE.md...\n";
    return 2;
  }
  for (int i = 1; i < argc; ++i) {
    const std::string path = argv[i];
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      std::cerr << path << ": cannot open file\n";
      return 1;
    }
    std::ostringstream text;
    text << in.rdbuf();
    in.close();
    std::string fresh;
    try {
      fresh = keepout::withSchemaTables(text.str());
    } catch (const std::invalid_argument& e) {
      std::cerr << path << ": " << e.what() << "\n";
      return 1;
    }
    if (fresh == text.str()) {
      std::cout << path << ": up to date\n";
      continue;
    }
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << fresh;
    if (!out) {
      std::cerr << path << ": cannot write\n";
      return 1;
    }
    std::cout << path << ": schema tables rewritten\n";
  }
  return 0;
}
