// Whole-image place descriptors for retrieval, one interface for every
// method (`--retrieval`):
//   tiny       a downsampled, patch-normalised thumbnail (SeqSLAM's
//              single-frame matcher): the floor any learned method must beat
//   densevlad  dense multi-scale RootSIFT (dense_sift.h), VLAD over a k-means vocabulary,
//              signed square root, intra-normalisation, PCA-whitening
//   proca      a trained run's place code (learning/place_encoder.h):
//              `full` keeps the flattened code as the paper does; `compact`
//              average-pools it on a grid, L2-normalises, PCA-whitens
// Descriptors are L2-normalised, so inner product is cosine similarity.
// Methods that learn parameters (vocabulary, PCA) learn them from the
// reference images.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "retrieval/gray_image.h"

namespace proca {

// Each method's own options; DescriptorOptions holds one of each and the
// settings every method shares.
struct TinyOptions {
  int width = 64, height = 48, patch = 8;  // thumbnail size, normalisation patch (px)
};

struct DenseVladOptions {
  int max_side = 640;                            // images are shrunk to this longer side first
  int grid_step = 4;                             // px between dense descriptors
  std::vector<float> bin_sizes = {4, 6, 8, 10};  // SIFT cell size (px) of each scale, as DenseVLAD
  int words = 128;                               // vocabulary size
  int max_training_descriptors = 150000;
  // Gaussian smoothing before each scale's gradients: M > 0 is VLFeat
  // vl_phow's sigma = sqrt((bin / M)^2 - 1/4), which DenseVLAD's code runs
  // with M = 6; 0 is sigma = bin / 3 (at least 0.5), this project's first
  // choice, twice as blurred: on the validation data (Nordland frames
  // 600-899, world 1's slices) 6 raised R@1 from 17.3 to 30.3 and the mean
  // of the slices from 62.9 to 66.1 (docs/experiments/2026-12-25-selection-protocol.md).
  double smoothing_magnif = 6;
  // The signed square root of the VLAD before intra-normalisation.
  // DenseVLAD's code has none (vl_vlad with NormalizeComponents, then L2);
  // with vl_phow's smoothing it made no difference beyond k-means' spread.
  bool signed_sqrt = false;
};

// What a PROCA run's place code becomes.
enum class ProcaCode {
  kFull,     // the flattened place code, as the paper keeps it
  kCompact,  // the learned place head's output; without one, grid-pooled and projected (CodeProjection)
};
// How a compact code without a place head is projected.
enum class CodeProjection {
  kSpan,    // onto the references' uncentred principal directions
  kWhiten,  // centred PCA-whitening
};
// "full", "compact"; "span", "whiten" (--descriptor, --proca-projection, descriptor.json).
std::string_view NameOf(ProcaCode code);
std::string_view NameOf(CodeProjection projection);
// Throw InputError naming the known ones for another name.
ProcaCode ProcaCodeNamed(const std::string& name);
CodeProjection CodeProjectionNamed(const std::string& name);
std::vector<std::string> ProcaCodeNames();
std::vector<std::string> CodeProjectionNames();

struct ProcaCodeOptions {
  std::filesystem::path model;         // run folder or checkpoint (proca train)
  ProcaCode descriptor = ProcaCode::kCompact;
  int grid = 0;  // compact: pooling cells per side (0: the trained code's, e.g. 32 for a 128 px run)
  // Side of the square each image is resized to before its place code is
  // computed (a multiple of 4); 0: DefaultPlaceTestInput of the run.
  int input = 0;
  // compact without a place head: kSpan keeps the full code's ranking when
  // pca_dimension >= references.
  CodeProjection projection = CodeProjection::kSpan;
  // Keep every reference's re-ranking map (view_shift.h) with the index
  // (`proca index --rerank-maps`; `recall --rerank` keeps them for its run).
  bool rerank_maps = false;
  // Codes of this many of the run's checkpoints (`model` and the ones
  // before it, every --checkpoint-every iterations), each normalised and
  // concatenated: a snapshot ensemble. 1: `model` alone.
  int snapshots = 1;
  // More runs of the same model (other seeds or training options): each one's
  // newest checkpoint codes too, normalised and concatenated after
  // `model`'s snapshots, so the cosine is the mean of the members' cosines.
  std::vector<std::filesystem::path> ensemble;
};

struct DescriptorOptions {
  std::string method = "densevlad";
  TinyOptions tiny;
  DenseVladOptions densevlad;
  ProcaCodeOptions proca;
  // The PCA step of the methods that learn one (densevlad, proca compact).
  int pca_dimension = 256;           // output size (at most the references' rank)
  double whitening_shrinkage = 0.1;  // eigenvalues + this x their mean: tempers whitening learned on few images
  std::uint64_t seed = 1;
  int threads = 2;
};

// The horizontal offset, in image widths, at which a candidate's place map
// best matches the query's (positive: the candidate's scene lies further
// right), and the mean cosine of the overlapping columns there. Two frames
// of one street a metre apart, seen by a side-looking camera, differ by such
// a shift, which a pooled global code does not measure.
struct ViewShift {
  double shift = 0;
  double correlation = 0;
};

// A candidate whose view shift is measured: its image and, when it is one
// of the references the descriptor was built from, its row among them (an
// index's row), by which a map kept with the index is found (-1: none).
struct ShiftCandidate {
  std::filesystem::path image;
  std::ptrdiff_t reference = -1;
};

class GlobalDescriptor {
 public:
  virtual ~GlobalDescriptor() = default;
  virtual std::string Method() const = 0;
  virtual int Dimension() const = 0;
  // Dimension() floats, L2-normalised. Deterministic.
  virtual std::vector<float> Encode(const GrayImage& image) const = 0;
  virtual std::vector<float> Encode(const std::filesystem::path& image) const = 0;
  // An image in memory. The methods that see grey (tiny, densevlad) read a
  // JPEG file as its decoded Y channel, which can differ from GrayPixels of
  // its RGB by a grey level, so the two overloads can differ slightly for
  // them; proca's are equal. `shift_columns`, when given, gets the image's
  // re-ranking map for ViewShifts(columns, ...) (empty for methods that
  // measure no view shift). Throws InputError for a malformed image.
  virtual std::vector<float> Encode(const ColorImage& image, std::vector<float>* shift_columns) const = 0;
  std::vector<float> Encode(const ColorImage& image) const { return Encode(image, nullptr); }
  // Writes the method and its learned parameters into `dir` (created).
  virtual void Save(const std::filesystem::path& dir) const = 0;

  // How far each candidate's view is shifted sideways against the query's
  // (ViewShift), for methods whose descriptor keeps an image layout (proca);
  // empty for the others. A candidate's map is read from the index when it
  // keeps them (--rerank-maps), else computed and cached by path; the
  // query's is the one its last Encode computed.
  virtual bool MeasuresViewShift() const { return false; }
  // Whether the references' maps are at hand (--rerank-maps), not computed
  // from their images when first asked for.
  virtual bool KeepsRerankMaps() const { return false; }
  virtual std::vector<ViewShift> ViewShifts(const std::filesystem::path& query,
                                            const std::vector<ShiftCandidate>& candidates) const;
  // The same for a query whose re-ranking map Encode(image, &columns) gave
  // (no state shared between queries: safe from several threads).
  virtual std::vector<ViewShift> ViewShifts(const std::vector<float>& query_columns,
                                            const std::vector<ShiftCandidate>& candidates) const;
};

// progress(done, total) while the references are encoded.
using EncodeProgress = std::function<void(std::size_t, std::size_t)>;

// Learns what the method needs from the reference images and returns the
// descriptor together with the references' descriptors (row per image).
// Throws InputError for an unknown method, no references or an unreadable
// image (naming it).
std::unique_ptr<GlobalDescriptor> TrainGlobalDescriptor(const DescriptorOptions& options,
                                                        const std::vector<std::filesystem::path>& references,
                                                        std::vector<std::vector<float>>* reference_descriptors,
                                                        const EncodeProgress& progress = {});

// Reads what Save wrote. Throws InputError for a missing or corrupt file.
std::unique_ptr<GlobalDescriptor> LoadGlobalDescriptor(const std::filesystem::path& dir);

// Throws InputError (prefixed by `origin` when given, e.g. the
// descriptor.json it was read from) for a parameter out of its range.
void CheckDescriptorOptions(const DescriptorOptions& options, const std::string& origin);

// Every method's name, as --retrieval takes it: {"tiny", "densevlad", "proca"}.
std::vector<std::string> RetrievalMethodNames();
// The same as one string: "tiny, densevlad, proca".
std::string KnownRetrievalMethods();

}  // namespace proca
