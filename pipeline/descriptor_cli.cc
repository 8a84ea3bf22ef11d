#include "pipeline/descriptor_cli.h"

#include "pipeline/option_checks.h"
#include "pipeline/path_options.h"

namespace proca {

void AddDescriptorOptions(CLI::App* cmd, DescriptorOptions* options) {
  cmd->add_option("--retrieval", options->method, "Descriptor method: " + KnownRetrievalMethods())
      ->capture_default_str()
      ->check(CLI::IsMember(RetrievalMethodNames()));
  Reads(cmd->add_option("--model", options->proca.model, "proca: a run folder (or checkpoint) from proca train"));
  cmd->add_option_function<std::string>(
         "--descriptor", [options](const std::string& name) { options->proca.descriptor = ProcaCodeNamed(name); },
         "proca: full (the flattened place code, as the paper) or compact (the learned place head's "
         "output; for runs without one, grid-pooled and PCA-whitened)")
      ->default_str(std::string(NameOf(options->proca.descriptor)))
      ->check(CLI::IsMember(ProcaCodeNames()));
  cmd->add_option("--proca-grid", options->proca.grid, "proca compact: pooling cells per side (0: the cells of the code at the run's place input)")->check(AtLeast(0))->capture_default_str();
  cmd->add_option("--proca-input", options->proca.input,
                  "proca: side of the square images are resized to for their place code, a multiple of 4 (0: three "
                  "times the run's place input; a run with a place head: its place input)")->check(AtLeast(0))
      ->capture_default_str();
  cmd->add_option("--proca-snapshots", options->proca.snapshots,
                  "proca: concatenate the codes of this many of the run's newest checkpoints (a snapshot ensemble; "
                  "each one costs an encoding)")->check(AtLeast(1))
      ->capture_default_str();
  Reads(cmd->add_option("--proca-ensemble", options->proca.ensemble,
                  "proca: more runs of the same model (other seeds or training options) whose codes are "
                  "concatenated with --model's, and whose place maps sit beside its when re-ranking aligns them (each "
                  "one costs an encoding)"));
  cmd->add_option_function<std::string>(
         "--proca-projection",
         [options](const std::string& name) { options->proca.projection = CodeProjectionNamed(name); },
         "proca compact without a place head: span (uncentred projection onto the references' principal "
         "directions) or whiten (centred PCA-whitening)")
      ->default_str(std::string(NameOf(options->proca.projection)))
      ->check(CLI::IsMember(CodeProjectionNames()));
  cmd->add_option("--tiny-width", options->tiny.width, "tiny: thumbnail width")->check(AtLeast(1))->capture_default_str();
  cmd->add_option("--tiny-height", options->tiny.height, "tiny: thumbnail height")->check(AtLeast(1))->capture_default_str();
  cmd->add_option("--tiny-patch", options->tiny.patch, "tiny: normalisation patch size")->check(AtLeast(1))->capture_default_str();
  cmd->add_option("--max-side", options->densevlad.max_side, "densevlad: shrink images to this longer side first")->check(AtLeast(16))
      ->capture_default_str();
  cmd->add_option("--grid-step", options->densevlad.grid_step, "densevlad: px between dense descriptors")->check(AtLeast(1))->capture_default_str();
  cmd->add_option("--bin-sizes", options->densevlad.bin_sizes, "densevlad: SIFT cell size (px), one per scale")->check(Above(0))
      ->capture_default_str()
      ->delimiter(',');
  cmd->add_option("--smoothing-magnif", options->densevlad.smoothing_magnif,
                  "densevlad: Gaussian smoothing of each scale, sigma = sqrt((bin / M)^2 - 1/4) as VLFeat's vl_phow "
                  "(DenseVLAD's code: 6); 0: sigma = bin / 3")
      ->check(Within(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--signed-sqrt", options->densevlad.signed_sqrt,
                  "densevlad: signed square root of the VLAD before intra-normalisation (DenseVLAD's code: false)")
      ->capture_default_str();
  cmd->add_option("--descriptor-seed", options->seed,
                  "densevlad: seed of the reference features sampled for the vocabulary and of its k-means")
      ->capture_default_str();
  cmd->add_option("--words", options->densevlad.words, "densevlad: vocabulary size")->check(AtLeast(1))->capture_default_str();
  cmd->add_option("--pca-dimension", options->pca_dimension, "densevlad, proca compact: output size after PCA-whitening")->check(AtLeast(1))
      ->capture_default_str();
  cmd->add_option("--whitening-shrinkage", options->whitening_shrinkage,
                  "densevlad: whiten by 1/sqrt(lambda + s*mean lambda)")->check(Within(0, 1))
      ->capture_default_str();
  cmd->add_option("--encode-threads", options->threads, "Images encoded in parallel")->check(AtLeast(1))->capture_default_str();
}

void AddIndexTypeOptions(CLI::App* cmd, PlaceIndexOptions* options) {
  cmd->add_option_function<std::string>(
         "--index-type", [options](const std::string& name) { options->type = IndexTypeNamed(name); },
         "Search structure: flat (exact), flat16 (exact on float16 codes), hnsw or ivfpq (approximate)")
      ->default_str(std::string(NameOf(options->type)))
      ->check(CLI::IsMember(IndexTypeNames()));
  cmd->add_option("--hnsw-m", options->hnsw_m, "hnsw: graph degree")->check(AtLeast(2))->capture_default_str();
  cmd->add_option("--hnsw-ef-construction", options->hnsw_ef_construction, "hnsw: candidate list while building")->check(AtLeast(1))
      ->capture_default_str();
  cmd->add_option("--hnsw-ef-search", options->hnsw_ef_search, "hnsw: candidate list while searching")->check(AtLeast(1))->capture_default_str();
  cmd->add_option("--ivf-lists", options->ivf_lists, "ivfpq: inverted lists (0: about 4 sqrt(N))")->check(AtLeast(0))->capture_default_str();
  cmd->add_option("--ivf-probes", options->ivf_probes, "ivfpq: lists visited per query")->check(AtLeast(1))->capture_default_str();
  cmd->add_option("--pq-bytes", options->pq_bytes, "ivfpq: bytes per code (0: automatic)")->check(AtLeast(0))->capture_default_str();
}

void AddRerankOptions(CLI::App* cmd, ShiftRerankOptions* options) {
  cmd->add_option("--rerank", options->k,
                  "PROCA: re-rank the top K candidates by their place maps aligned sideways to the query's (0: off)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--rerank-radius", options->radius_m,
                  "... only those whose camera lies within this many metres of the top-1's")
      ->capture_default_str()
      ->check(Above(0));
}

}  // namespace proca
