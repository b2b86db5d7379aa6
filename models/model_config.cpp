#include "models/model_config.h"

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config_section.h"
#include "core/species_table.h"

namespace xmogen {

using nlohmann::json;

ModelConfig loadModelConfig(const std::filesystem::path& path) {
  return parseModelConfig(readFile(path), path.string());
}

ModelConfig parseModelConfig(const std::string& text, const std::string& where) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(where + ": not valid JSON: " + e.what());
  }
  const std::string& f = where;
  if (!doc.is_object() || !doc.contains("name") || !doc["name"].is_string())
    throw std::runtime_error(f + ": name: expected the config's name as a string");
  static const std::set<std::string> kSections{"name",   "text", "cgae",  "ae",    "mcm",
                                               "mtrans", "flow", "train", "sample"};
  for (const auto& [key, value] : doc.items())
    if (!kSections.count(key)) throw std::runtime_error(f + ": " + key + ": unknown section");
  ModelConfig c;
  c.name = doc["name"].get<std::string>();
  {
    ConfigSection s(doc, "text", f);
    s.positive("width", &c.text.width).positive("layers", &c.text.layers);
    s.positive("heads", &c.text.heads).positive("max_words", &c.text.max_words);
    s.positive("min_word_count", &c.text.min_word_count).nonNegative("dropout", &c.text.dropout, 1);
    s.divisible("width", c.text.width, "heads", c.text.heads);
    s.finish();
  }
  {
    ConfigSection s(doc, "cgae", f);
    s.positive("hidden", &c.cgae.hidden).positive("layers", &c.cgae.layers);
    s.positive("latent", &c.cgae.latent).nonNegative("beta", &c.cgae.beta);
    s.finish();
  }
  {
    ConfigSection s(doc, "ae", f);
    s.positive("width", &c.ae.width).positive("latent", &c.ae.latent);
    s.positive("res_blocks", &c.ae.res_blocks).positive("dilation_growth", &c.ae.dilation_growth);
    s.nonNegative("morph_weight", &c.ae.morph_weight).nonNegative("foot_weight", &c.ae.foot_weight);
    s.oneOf("recon_weighting", &c.ae.recon_weighting, {"uniform", "group_balanced"});
    s.oneOf("bottleneck", &c.ae.bottleneck, {"none", "vq", "fsq", "rvq"});
    s.positive("codebook_size", &c.ae.codebook_size).positive("rvq_levels", &c.ae.rvq_levels);
    s.positive("fsq_levels", &c.ae.fsq_levels);
    s.finish();
  }
  {
    ConfigSection s(doc, "mcm", f);
    s.positive("hidden", &c.mcm.hidden);
    s.finish();
  }
  {
    ConfigSection s(doc, "mtrans", f);
    s.positive("width", &c.mtrans.width).positive("layers", &c.mtrans.layers);
    s.positive("heads", &c.mtrans.heads).positive("ffn", &c.mtrans.ffn);
    s.nonNegative("dropout", &c.mtrans.dropout, 1).nonNegative("cond_drop", &c.mtrans.cond_drop, 1);
    s.boolean("use_words", &c.mtrans.use_words).boolean("use_tpose", &c.mtrans.use_tpose);
    s.oneOf("text_mode", &c.mtrans.text_mode, {"cross", "adaln"});
    s.divisible("width", c.mtrans.width, "heads", c.mtrans.heads);
    s.finish();
  }
  {
    ConfigSection s(doc, "flow", f);
    s.positive("width", &c.flow.width).positive("blocks", &c.flow.blocks);
    s.positive("draws", &c.flow.draws).nonNegative("guide_weight", &c.flow.guide_weight);
    s.finish();
  }
  {
    ConfigSection s(doc, "train", f);
    s.positive("batch", &c.train.batch).nonNegative("lr", &c.train.lr);
    s.positive("warmup_steps", &c.train.warmup_steps);
    s.nonNegative("weight_decay", &c.train.weight_decay)
        .nonNegative("grad_clip", &c.train.grad_clip);
    s.nonNegative("ema_decay", &c.train.ema_decay, 1);
    s.positive("log_every", &c.train.log_every)
        .positive("checkpoint_every", &c.train.checkpoint_every);
    s.positive("window_frames", &c.train.window_frames)
        .positive("gen_max_frames", &c.train.gen_max_frames);
    s.positive("textenc_steps", &c.train.textenc_steps).positive("cgae_steps", &c.train.cgae_steps);
    s.positive("ae_steps", &c.train.ae_steps).positive("mcm_steps", &c.train.mcm_steps);
    s.positive("gen_steps", &c.train.gen_steps);
    if (c.train.window_frames % 4 != 0)
      throw std::runtime_error(f +
                               ": train.window_frames: must be a multiple of 4 (two "
                               "stride-2 stages)");
    if (c.train.gen_max_frames % 4 != 0)
      throw std::runtime_error(f +
                               ": train.gen_max_frames: must be a multiple of 4 (two "
                               "stride-2 stages)");
    s.finish();
  }
  {
    ConfigSection s(doc, "sample", f);
    s.positive("iterations", &c.sample.iterations).positive("ode_steps", &c.sample.ode_steps);
    s.nonNegative("guidance", &c.sample.guidance)
        .oneOf("solver", &c.sample.solver, {"euler", "heun"});
    s.nonNegative("temperature", &c.sample.temperature);
    s.oneOf("guidance_schedule", &c.sample.guidance_schedule, {"constant", "linear"});
    s.finish();
  }
  return c;
}

ModelConfig builtinModelConfig(const std::string& name) {
  // variants.json sits next to the configs but holds overrides (models/config_variants.h).
  static const char* kVariantsStem = "variants";
  const auto dir = resourceDir() / "configs";
  const auto path = dir / (name + ".json");
  if (name == kVariantsStem || !std::filesystem::exists(path)) {
    std::string have;
    if (std::filesystem::is_directory(dir))
      for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".json" && e.path().stem() != kVariantsStem)
          have += " " + e.path().stem().string();
    throw std::runtime_error("unknown config '" + name + "' (have:" + have + ")");
  }
  return loadModelConfig(path);
}

std::string modelConfigJson(const ModelConfig& c) {
  const json j{{"name", c.name},
               {"text",
                {{"width", c.text.width},
                 {"layers", c.text.layers},
                 {"heads", c.text.heads},
                 {"max_words", c.text.max_words},
                 {"min_word_count", c.text.min_word_count},
                 {"dropout", c.text.dropout}}},
               {"cgae",
                {{"hidden", c.cgae.hidden},
                 {"layers", c.cgae.layers},
                 {"latent", c.cgae.latent},
                 {"beta", c.cgae.beta}}},
               {"ae",
                {{"width", c.ae.width},
                 {"latent", c.ae.latent},
                 {"res_blocks", c.ae.res_blocks},
                 {"dilation_growth", c.ae.dilation_growth},
                 {"morph_weight", c.ae.morph_weight},
                 {"foot_weight", c.ae.foot_weight},
                 {"recon_weighting", c.ae.recon_weighting},
                 {"bottleneck", c.ae.bottleneck},
                 {"codebook_size", c.ae.codebook_size},
                 {"rvq_levels", c.ae.rvq_levels},
                 {"fsq_levels", c.ae.fsq_levels}}},
               {"mcm", {{"hidden", c.mcm.hidden}}},
               {"mtrans",
                {{"width", c.mtrans.width},
                 {"layers", c.mtrans.layers},
                 {"heads", c.mtrans.heads},
                 {"ffn", c.mtrans.ffn},
                 {"dropout", c.mtrans.dropout},
                 {"cond_drop", c.mtrans.cond_drop},
                 {"use_words", c.mtrans.use_words},
                 {"use_tpose", c.mtrans.use_tpose},
                 {"text_mode", c.mtrans.text_mode}}},
               {"flow",
                {{"width", c.flow.width},
                 {"blocks", c.flow.blocks},
                 {"draws", c.flow.draws},
                 {"guide_weight", c.flow.guide_weight}}},
               {"train",
                {{"batch", c.train.batch},
                 {"lr", c.train.lr},
                 {"warmup_steps", c.train.warmup_steps},
                 {"weight_decay", c.train.weight_decay},
                 {"grad_clip", c.train.grad_clip},
                 {"ema_decay", c.train.ema_decay},
                 {"log_every", c.train.log_every},
                 {"checkpoint_every", c.train.checkpoint_every},
                 {"window_frames", c.train.window_frames},
                 {"gen_max_frames", c.train.gen_max_frames},
                 {"textenc_steps", c.train.textenc_steps},
                 {"cgae_steps", c.train.cgae_steps},
                 {"ae_steps", c.train.ae_steps},
                 {"mcm_steps", c.train.mcm_steps},
                 {"gen_steps", c.train.gen_steps}}},
               {"sample",
                {{"iterations", c.sample.iterations},
                 {"ode_steps", c.sample.ode_steps},
                 {"guidance", c.sample.guidance},
                 {"solver", c.sample.solver},
                 {"temperature", c.sample.temperature},
                 {"guidance_schedule", c.sample.guidance_schedule}}}};
  return j.dump(1);
}

}  // namespace xmogen
