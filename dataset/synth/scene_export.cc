#include "dataset/synth/scene_export.h"

#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

#include "core/text_io.h"

namespace proca::synth {

void WriteStaticScenePly(const std::filesystem::path& path, const Scene& scene) {
  std::size_t nv = 0, nf = 0;
  for (const SceneObject& o : scene.objects) {
    if (o.role != ObjectRole::kStatic) continue;
    nv += o.mesh.positions.size();
    nf += o.mesh.triangles.size();
  }
  std::ostringstream out(std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment proca synthetic world, static geometry, ENU metres\n"
      << "element vertex " << nv << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << nf << "\nproperty list uchar int vertex_indices\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  const auto put = [&out](const void* p, std::size_t n) { out.write(static_cast<const char*>(p), static_cast<std::streamsize>(n)); };
  for (const SceneObject& o : scene.objects) {
    if (o.role != ObjectRole::kStatic) continue;
    for (const auto& p : o.mesh.positions) put(p.data(), 3 * sizeof(float));
  }
  std::int32_t base = 0;
  for (const SceneObject& o : scene.objects) {
    if (o.role != ObjectRole::kStatic) continue;
    for (const Triangle& t : o.mesh.triangles) {
      const std::uint8_t three = 3;
      put(&three, 1);
      for (std::uint32_t v : t.v) {
        const std::int32_t idx = base + static_cast<std::int32_t>(v);
        put(&idx, 4);
      }
      const Rgb& c = scene.materials[t.material].tint;
      const std::uint8_t rgb[3] = {static_cast<std::uint8_t>(std::min(1.0f, c.r) * 255),
                                   static_cast<std::uint8_t>(std::min(1.0f, c.g) * 255),
                                   static_cast<std::uint8_t>(std::min(1.0f, c.b) * 255)};
      put(rgb, 3);
    }
    base += static_cast<std::int32_t>(o.mesh.positions.size());
  }
  WriteFileAtomically(path, out.str());
}

}  // namespace proca::synth
