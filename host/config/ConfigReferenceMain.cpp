/// \file ConfigReferenceMain.cpp
/// gavel_config_reference: prints the key and preset reference generated from the key table,
/// or with `--update docs/configuration.md` replaces the generated block of that file (between
/// the markers below). tests/host checks that the file is up to date.
#include "core/Error.hpp"
#include "host/config/ConfigKeys.hpp"
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

int main(int argc, char** argv) {
  using namespace gavel::host;
  try {
    if (argc == 1) {
      std::cout << configReferenceMarkdown();
      return 0;
    }
    if (argc == 3 && std::string(argv[1]) == "--update") {
      std::ifstream in(argv[2]);
      if (!in) throw gavel::Error("gavel_config_reference: cannot read " + std::string(argv[2]));
      std::ostringstream text;
      text << in.rdbuf();
      const std::string updated = replaceGeneratedReference(text.str());
      std::ofstream out(argv[2], std::ios::trunc);
      out << updated;
      if (!out) throw gavel::Error("gavel_config_reference: cannot write " + std::string(argv[2]));
      return 0;
    }
    std::cerr << "usage: gavel_config_reference [--update docs/configuration.md]\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
