// PROCA's training layout: the label file (the authors' JSON) and the
// training poses beside it (learning/training_data.h, place_labels.h).
// Input: labels JSON, "====" line, ground-truth-training-images.txt.
#include "dataset/cmu_dataset.h"
#include "fuzz/fuzz_input.h"
#include "learning/place_labels.h"
#include "learning/training_data.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::WriteParts(data, size, {"training/labels.json", std::string("training/") + kTrainingPosesFile});
  // Images the labels of the seed corpus name (existence is what is read).
  for (const char* d : {"trainA", "trainAO", "trainB"}) {
    fuzz::WriteFile(std::string("training/CMU_urban/") + d + "/img_00001_c0_1.jpg", "x");
    fuzz::WriteFile(std::string("training/CMU_urban/") + d + "/img_00002_c1_2.jpg", "x");
  }
  fuzz::ExpectOnlyInputError([&] {
    TrainingSet set = LoadTrainingSet(fuzz::WorkDir() / "training");
    LoadPlaceLabels(PlaceLabelOptions{}, &set);
  });
  return 0;
}
