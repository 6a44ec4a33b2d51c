#include <iostream>

#include "cli/app.h"

int main(int argc, char** argv) {
  hcpp::cli::Terminal terminal{std::cout, std::cerr};
  return hcpp::cli::runHcpp(argc, argv, terminal);
}
