// The main of every test executable: GoogleTest's, after the heap tuning
// proca's own main makes, so that tests which train or code in-process run
// at the speed the command does (see core/heap_allocation.h).
#include <gtest/gtest.h>

#include "core/heap_allocation.h"

int main(int argc, char** argv) {
  proca::KeepLargeBlocksOnTheHeap();
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
