#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "core/heap_allocation.h"
#include "pipeline/cli.h"

int main(int argc, char** argv) {
  // OpenMP threads that spin while they wait take the core another process
  // needs, and then every parallel region waits for the thread that lost
  // its core: LibTorch training fell from 6.5 to 0.05 it/s beside one busy
  // process. libgomp reads its wait policy when it is loaded, before main,
  // so proca re-executes itself once with a passive policy (a policy the
  // user set is kept).
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
    char self[4096];
    const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    if (n > 0) {
      self[n] = '\0';
      ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
      ::execv(self, argv);  // by its own path, so that ps still says proca; if that fails, run as we are
    }
  }
  proca::KeepLargeBlocksOnTheHeap();  // why: core/heap_allocation.h
  std::vector<std::string> args(argv, argv + argc);
  return proca::RunCli(args, std::cout, std::cerr);
}
