#pragma once

namespace proca {

// Makes glibc serve large blocks from the heap and keep freed memory, for a
// process that trains or codes with LibTorch (call once, first in main).
//
// glibc serves every block above its mmap threshold (128 KiB at first, 32
// MiB at most) with fresh pages and hands them back on free, so each of
// LibTorch's activation tensors (MiBs at a time) is page-faulted in and
// zeroed anew at every use: 60 % of a training step. After this call blocks
// come from the heap (glibc still maps a block the heap cannot give), and
// only a free top above 1 GiB is trimmed, so the process keeps about its
// peak. Measured: proca train 1.83 -> 3.54 it/s (cpu profile); the tiny
// demo test, run in a test executable without it, took 530 s against the
// proca binary's 267 s for the same demo.
void KeepLargeBlocksOnTheHeap();

}  // namespace proca
