// proca index: encode a map's reference images and save the retrieval index.
#include <memory>

#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/output_lock.h"
#include "dataset/image_header.h"
#include "mapping/map_builder.h"
#include "pipeline/commands.h"
#include "pipeline/descriptor_cli.h"
#include "pipeline/progress_bar.h"
#include "pipeline/path_options.h"
#include "retrieval/retrieval_index.h"

namespace proca {
namespace {

struct IndexOptions {
  std::filesystem::path map, images, out;
  DescriptorOptions descriptor;
  PlaceIndexOptions search;
};

int Run(const IndexOptions& options, const CommandIo& io) {
  const std::filesystem::path store = MapStoreOf(options.map);
  const ReferenceMap map = LoadReferenceMap(store);
  // One run per output: two would share OUT.partial.
  const OutputLock lock(LockFileBeside(options.out), "the index " + options.out.string());
  RetrievalIndex::CheckOutput(options.out, MapFingerprint(map));  // before the encoding, not after
  if (options.descriptor.proca.rerank_maps && options.descriptor.method != "proca") {
    throw InputError("--rerank-maps keeps PROCA place maps; --retrieval " + options.descriptor.method + " has none");
  }
  const std::filesystem::path images = options.images.empty() ? MapImageDir(options.map) : options.images;
  spdlog::info("index: {} reference images from {}, method {}", map.images.size(), images.string(),
               options.descriptor.method);
  // Decoders fill a cut-short image with grey and only warn, unnamed: check
  // each one whole here, as map and localize do, before any is encoded.
  for (const MapImage& im : map.images) {
    const std::filesystem::path p = images / im.name;
    const ImageFileCheck check = CheckImageFile(p);
    if (!check.size) throw InputError::InFile(p.string(), "not a readable JPEG or PNG image");
    if (!check.complete) throw InputError::InFile(p.string(), "image file is cut short (truncated)");
  }
  ProgressBar bar(io.err, "index", "images", io.interactive);
  const RetrievalIndex index = RetrievalIndex::Build(
      map, images, options.descriptor, [&](std::size_t d, std::size_t n) { bar.Update(d, n); }, options.search);
  bar.Finish();
  index.Save(options.out);
  char line[256];
  std::snprintf(line, sizeof line,
                "index: %zu images, %d floats (%zu bytes) per image, %s index %.0f bytes per image, %.1f images/s\n",
                index.size(), index.descriptor().Dimension(), index.BytesPerImage(), std::string(NameOf(options.search.type)).c_str(),
                index.IndexBytesPerImage(), index.encode_seconds() > 0 ? index.size() / index.encode_seconds() : 0.0);
  io.err << line;
  if (index.descriptor().KeepsRerankMaps()) io.err << "index: re-ranking maps kept (--rerank-maps)\n";
  io.out << "wrote " << options.out.string() << '\n';
  return 0;
}

}  // namespace

void AddIndexCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<IndexOptions>();
  CLI::App* cmd = app.add_subcommand("index", "Encode a map's reference images and build the retrieval index");
  ReadsMap(cmd->add_option("--map", options->map, "Map folder (from proca map)"))->required();
  Reads(cmd->add_option("--images", options->images, "Reference image folder (default: the one the map was built from)"));
  Writes(cmd->add_option("--out", options->out, "Index folder"), {".partial", ".old"})->required();
  AddDescriptorOptions(cmd, &options->descriptor);
  cmd->add_flag("--rerank-maps", options->descriptor.proca.rerank_maps,
                "proca: keep every reference's re-ranking map in the index (about 98 KB an image at 384 px), so that "
                "localize/recall --rerank read a candidate's instead of encoding its image again");
  AddIndexTypeOptions(cmd, &options->search);
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
