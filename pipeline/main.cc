#include <malloc.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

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
  // glibc serves every block above its mmap threshold (128 KiB at first, 32
  // MiB at most) with fresh pages and hands them back on free, so each of
  // LibTorch's activation tensors (MiBs at a time) was page-faulted in and
  // zeroed anew at every use: 60 % of a training step. Blocks now come from
  // the heap (glibc still maps a block the heap cannot give), and only a
  // free top above 1 GiB is trimmed, so the process keeps about its peak.
  // Measured: proca train 1.83 -> 3.54 it/s (cpu profile); with a place
  // batch of 16, whose activations pass 32 MiB, 1.42 -> 2.20 it/s.
  ::mallopt(M_MMAP_MAX, 0);
  ::mallopt(M_TRIM_THRESHOLD, 1 << 30);
  std::vector<std::string> args(argv, argv + argc);
  return proca::RunCli(args, std::cout, std::cerr);
}
