#include "learning/proca_config.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/json_fields.h"

namespace proca {

using json = nlohmann::json;

ProcaProfile ProcaProfileByName(const std::string& name) {
  ProcaProfile p;
  p.name = name;
  if (name == "paper") {
    // docs/proca-reference.md: resize 256, crop 216, 256 x 54 x 54 place code, batch of 2 images.
    p.load_size = 256, p.crop_size = 216, p.base_channels = 64, p.residual_blocks = 4;
    p.appearance_dim = 8, p.discriminator_layers = 5, p.discriminator_scales = 3;
  } else if (name == "cpu") {
    // A quarter of the channels, 64 px crops and two residual blocks: measured
    // at >= 2 iterations/s on two cores (README).
    p.load_size = 72, p.crop_size = 64, p.base_channels = 16, p.residual_blocks = 2;
    p.appearance_dim = 8, p.discriminator_layers = 3, p.discriminator_scales = 2;
    p.place_input_max = 128, p.test_input_factor = 3;
  } else {
    throw InputError("unknown profile '" + name + "' (known: cpu, paper)");
  }
  return p;
}

int DefaultPlaceInput(const ProcaProfile& profile, int image_side) {
  if (profile.place_input_max <= profile.crop_size) return profile.crop_size;
  const int most = profile.place_input_max;
  const int side = image_side > 0 ? std::min(most, image_side / 4 * 4) : most;
  return std::max(profile.crop_size, side);
}

int DefaultPlaceTestInput(const ProcaModelSpec& spec) {
  const int trained = spec.PlaceInput();
  // A place head's output is the descriptor as trained, so it stays at the scale it was trained at.
  return spec.place_head_channels == 0 ? spec.profile.test_input_factor * trained : trained;
}

std::vector<std::pair<std::string, double*>> ProcaLossWeights::Named() {
  return {{"self_reconstruction", &self_reconstruction},
          {"cross_cycle", &cross_cycle},
          {"geometry", &geometry},
          {"cross_cycle_geometry", &cross_cycle_geometry},
          {"appearance_adversarial", &appearance_adversarial},
          {"occlusion_adversarial", &occlusion_adversarial},
          {"place_adversarial", &place_adversarial},
          {"appearance_regression", &appearance_regression},
          {"place_regression", &place_regression},
          {"kl", &kl},
          {"classification_generator", &classification_generator},
          {"classification_discriminator", &classification_discriminator},
          {"place_contrastive", &place_contrastive}};
}

std::vector<std::pair<std::string, double>> ProcaLossWeights::Named() const {
  ProcaLossWeights copy = *this;  // the one list of names lives in the mutable overload
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [name, p] : copy.Named()) out.emplace_back(name, *p);
  return out;
}

bool IsProcaVariant(const std::string& v) { return v == "full" || v == "A" || v == "O" || v == "all"; }

ProcaParts ProcaPartsOfVariant(const std::string& variant) {
  ProcaParts parts;
  if (variant == "full") return parts;
  if (variant == "A") {
    parts.occlusion = parts.geometry = false;
  } else if (variant == "O") {
    parts.appearance = false;
  } else if (variant == "all") {
    parts.occlusion = parts.geometry = parts.appearance = parts.translation = false;
  } else {
    throw InputError("unknown variant '" + variant + "' (known: full, A, O, all)");
  }
  return parts;
}

namespace {

json ProfileJson(const ProcaProfile& p) {
  return {{"name", p.name},
          {"load_size", p.load_size},
          {"crop_size", p.crop_size},
          {"base_channels", p.base_channels},
          {"residual_blocks", p.residual_blocks},
          {"appearance_dim", p.appearance_dim},
          {"discriminator_layers", p.discriminator_layers},
          {"discriminator_scales", p.discriminator_scales},
          {"batch_pairs", p.batch_pairs},
          {"flip", p.flip}};
}

}  // namespace

std::string ProcaModelSpecToJson(const ProcaModelSpec& s) {
  json j = {{"format", "proca-model-1"},
            {"profile", ProfileJson(s.profile)},
            {"variant", s.variant},
            {"parts",
             {{"occlusion", s.parts.occlusion},
              {"geometry", s.parts.geometry},
              {"appearance", s.parts.appearance},
              {"translation", s.parts.translation}}},
            {"appearances", s.appearances},
            {"occlusion_labels", s.occlusion_labels},
            {"place_head_channels", s.place_head_channels},
            {"place_input_size", s.place_input_size}};
  return j.dump(1);
}

ProcaModelSpec ProcaModelSpecFromJson(const std::string& text, const std::string& origin) {
  try {
    const json j = json::parse(text);
    if (j.value("format", "") != "proca-model-1") {
      throw InputError::InFile(origin, "not a PROCA model description (format '" +
                                           j.value("format", "") + "')");
    }
    ProcaModelSpec s;
    const json& p = j.at("profile");
    s.profile.name = p.at("name").get<std::string>();
    try {
      const ProcaProfile named = ProcaProfileByName(s.profile.name);
      s.profile.place_input_max = named.place_input_max;
      s.profile.test_input_factor = named.test_input_factor;
    } catch (const InputError& e) {
      throw InputError::InFile(origin, e.what());
    }
    s.profile.load_size = JsonInt(p.at("load_size"));
    s.profile.crop_size = JsonInt(p.at("crop_size"));
    s.profile.base_channels = JsonInt(p.at("base_channels"));
    s.profile.residual_blocks = JsonInt(p.at("residual_blocks"));
    s.profile.appearance_dim = JsonInt(p.at("appearance_dim"));
    s.profile.discriminator_layers = JsonInt(p.at("discriminator_layers"));
    s.profile.discriminator_scales = JsonInt(p.at("discriminator_scales"));
    s.profile.batch_pairs = JsonInt(p.at("batch_pairs"));
    s.profile.flip = p.at("flip").get<bool>();
    s.variant = j.at("variant").get<std::string>();
    const json& parts = j.at("parts");
    s.parts.occlusion = parts.at("occlusion").get<bool>();
    s.parts.geometry = parts.at("geometry").get<bool>();
    s.parts.appearance = parts.at("appearance").get<bool>();
    s.parts.translation = parts.at("translation").get<bool>();
    s.appearances = j.at("appearances").get<std::vector<std::string>>();
    s.occlusion_labels = j.at("occlusion_labels").get<bool>();
    s.place_head_channels = JsonIntOr(j, "place_head_channels", 0);  // runs from before the head have none
    s.place_input_size = JsonIntOr(j, "place_input_size", 0);        // and from before this, the crop size
    if (s.place_input_size != 0 && (s.place_input_size < 16 || s.place_input_size % 4 != 0)) {
      throw InputError::InFile(origin, "place_input_size must be 0 or a multiple of 4 of at least 16");
    }
    return s;
  } catch (const json::exception& e) {
    throw InputError::InFile(origin, std::string("bad PROCA model description: ") + e.what());
  }
}

std::string ProcaSpecMismatch(const ProcaModelSpec& want, const ProcaModelSpec& have) {
  const json a = json::parse(ProcaModelSpecToJson(want)), b = json::parse(ProcaModelSpecToJson(have));
  std::string diff;
  for (const char* key : {"profile", "variant", "parts", "appearances", "occlusion_labels", "place_head_channels",
                          "place_input_size"}) {
    if (a.at(key) != b.at(key)) {
      diff += std::string(diff.empty() ? "" : "; ") + key + " " + b.at(key).dump() + " (asked for " +
              a.at(key).dump() + ")";
    }
  }
  return diff;
}

double LearningRateScale(const ProcaOptimiser& optimiser, int iteration, int iterations) {
  const int start = optimiser.lr_decay_start;
  if (start <= 0 || iteration <= start) return 1.0;
  return 1.0 - static_cast<double>(iteration - start) / (iterations - start + 1);
}

}  // namespace proca
