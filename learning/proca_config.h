// What a PROCA run is: the network sizes (profile), which parts of the model
// are trained (variant), the weight of every loss term and the optimiser
// settings. Plain data, no LibTorch, so that the command line and the
// retrieval code can read a run's configuration without compiling torch.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace proca {

// Network and input sizes. `paper` is the authors' setting; `cpu` is small
// enough to train at >= 2 iterations/s on two cores.
struct ProcaProfile {
  std::string name;
  int load_size = 0;        // images are resized to load_size x load_size
  int crop_size = 0;        // random square crop while training; test images resized to it
  int base_channels = 0;    // channels of the 7x7 stem; the place code has 4x this
  int residual_blocks = 0;  // in the encoders and in the generator
  int appearance_dim = 0;   // length of the appearance code
  int discriminator_layers = 0;  // stride-2 convolutions of the image discriminators
  int discriminator_scales = 0;  // scales of the multi-scale occlusion PatchGAN
  int batch_pairs = 1;      // unpaired (x, y) pairs per iteration
  bool flip = true;         // random horizontal flip while training
  // The place input DefaultPlaceInput raises the crop to (at most this
  // side; 0: the crop), and the factor DefaultPlaceTestInput codes test
  // images at over the trained place input. `cpu`: 128 and 3. They follow
  // from the profile's name (ProcaProfileByName), not from a model's file.
  int place_input_max = 0;
  int test_input_factor = 1;

  int PlaceChannels() const { return 4 * base_channels; }
  int PlaceSize() const { return crop_size / 4; }
};

// "paper" or "cpu"; throws InputError for anything else.
ProcaProfile ProcaProfileByName(const std::string& name);

// The place input a profile trains the contrastive term at unless told
// (ProcaModelSpec::place_input_size): 128 for `cpu`, whose 64 px crops lose
// the detail that tells places apart (measured in the README), but never
// more than the images' shorter side (`image_side`; 0 when unknown), nor
// less than the crop size: upsampling adds no detail (measured on 64 x 32
// Nordland frames: worse). The crop size for other profiles.
int DefaultPlaceInput(const ProcaProfile& profile, int image_side);

// Which parts of PROCA take part. The four variants of the paper's
// evaluation are four settings of these flags on one code path.
struct ProcaParts {
  bool occlusion = true;    // occlusion encoder and the two occlusion discriminators
  bool geometry = true;     // geometry (eq. 9) and cross-cycle geometry (eq. 10) consistency
  bool appearance = true;   // appearance encoder, image discriminator + classifier, KL, latent regression
  bool translation = true;  // cross-cycle translation, place adversarial and place regression
};

// "full", "A" (no anti-occlusion parts), "O" (no appearance handling),
// "all" (place encoder trained for self-reconstruction only).
ProcaParts ProcaPartsOfVariant(const std::string& variant);
bool IsProcaVariant(const std::string& variant);

// Weights of eq. 11 and eq. 15, one per logged term.
struct ProcaLossWeights {
  double self_reconstruction = 10;  // L1 recon
  double cross_cycle = 10;          // eq. 4
  double geometry = 10;             // eq. 9
  double cross_cycle_geometry = 10; // eq. 10
  double appearance_adversarial = 1;  // eq. 6, image discriminator
  double occlusion_adversarial = 1;   // eq. 6, occlusion discriminators
  double place_adversarial = 1;       // eq. 7
  double appearance_regression = 10;  // L1 on a sampled appearance code
  double place_regression = 1;        // L1 between place codes (not given by the authors)
  double kl = 0.01;
  double classification_generator = 5;      // eq. 14, generator side
  double classification_discriminator = 1;  // eq. 14, discriminator side
  // Not in the paper: a supervised contrastive loss on the place code from
  // place labels (ProcaPlaceSupervision); inactive without labels.
  double place_contrastive = 1;

  // Every weight by the name its term is logged under, in one place for
  // the trainer, the run's model.json and `--weight NAME=VALUE`.
  std::vector<std::pair<std::string, double*>> Named();
  std::vector<std::pair<std::string, double>> Named() const;
};

// The contrastive place term's batch: `places` anchors, each with one image
// of the same place from another domain (2 x places images through E^p).
// The code — through the place head when there is one — is flattened and
// L2-normalised, and compared by cosine over `temperature`.
struct ProcaPlaceSupervision {
  int places = 8;
  double temperature = 0.1;
  int head_channels = 0;  // the place head (ProcaModelSpec); 0: the term acts on the code itself
  // Side of the square images the term encodes (ProcaModelSpec::place_input_size); 0: DefaultPlaceInput.
  int input_size = 0;
};

struct ProcaOptimiser {
  double lr = 1e-4, beta1 = 0.5, beta2 = 0.999, weight_decay = 1e-4;
  double place_discriminator_lr = 4e-5;
  int place_discriminator_steps = 3;  // D_p updates per generator update
  // 0: constant rates. Otherwise every rate decays linearly from this
  // iteration towards 0 at the run's last one (as DRIT, which PROCA builds on).
  int lr_decay_start = 0;
};

// The factor on every learning rate at `iteration` (1-based) of a run of
// `iterations`: 1 up to optimiser.lr_decay_start, then linearly down to
// 1 / (iterations - lr_decay_start + 1) at the last iteration.
double LearningRateScale(const ProcaOptimiser& optimiser, int iteration, int iterations);

// One domain of the training data: an appearance (e.g. "A" or "summer")
// with or without occlusion.
struct ProcaDomain {
  std::string folder;  // as listed in the label file, e.g. "CMU_urban/trainAO"
  int appearance = 0;  // index into the appearance list
  bool occluded = false;
};

// Everything a checkpoint must agree on to be loaded into a network.
struct ProcaModelSpec {
  ProcaProfile profile;
  std::string variant = "full";
  ProcaParts parts;                       // after the data's limits (no labels: no occlusion parts)
  std::vector<std::string> appearances;   // appearance domain names, one-hot order
  bool occlusion_labels = true;           // the data says which images are occluded
  // Channels of the learned place head (a 1x1 convolution of the place
  // code, trained by the contrastive place term; its flattened output is
  // the compact descriptor). 0: no head (no place labels, or older runs).
  int place_head_channels = 0;
  // Side of the square input of the place code as a descriptor, and of the
  // contrastive term's images (cropped from images resized in the same
  // proportion as load_size : crop_size). The encoder is convolutional, so
  // the translation losses keep their crop size. 0: the crop size (the
  // paper; runs without place labels; older runs).
  int place_input_size = 0;

  int PlaceInput() const { return place_input_size > 0 ? place_input_size : profile.crop_size; }
  int PlaceLoad() const {
    return PlaceInput() == profile.crop_size ? profile.load_size
                                             : (PlaceInput() * profile.load_size + profile.crop_size / 2) / profile.crop_size;
  }
  // Cells per side of the place code of a PlaceInput() image.
  int PlaceCodeSize() const { return PlaceInput() / 4; }

  int Appearances() const { return static_cast<int>(appearances.size()); }
  // D_p's classes: appearance x occlusion when labelled, else appearance.
  int PlaceClasses() const { return occlusion_labels ? 2 * Appearances() : Appearances(); }
};

// The side a `cpu` run's place code is computed at as a descriptor unless
// told (ProcaCodeOptions::input): three times the run's place input,
// whatever the images' size. The encoder is convolutional, so a larger test
// image gives a finer code of the same filters; measured, R@1 rises from
// 128 to 384 px on the synthetic urban slice and flattens beyond, and on
// Nordland's 64 x 32 frames (place input 64) it rises from 52.7 at 64 px to
// 61.1 at 192 although that upsamples them (README). Runs with a place
// head, and other profiles: the place input (the head's output as trained;
// the paper's protocol).
int DefaultPlaceTestInput(const ProcaModelSpec& spec);

// JSON text of a spec, and back. FromJson throws InputError naming `origin`.
std::string ProcaModelSpecToJson(const ProcaModelSpec& spec);
ProcaModelSpec ProcaModelSpecFromJson(const std::string& json, const std::string& origin);

// Empty if `have` can load weights saved as `want`; else what differs.
std::string ProcaSpecMismatch(const ProcaModelSpec& want, const ProcaModelSpec& have);

}  // namespace proca
