#include <iostream>
#include <string>
#include <vector>

#include "pipeline/cli.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv, argv + argc);
  return proca::RunCli(args, std::cout, std::cerr);
}
