#include "models/evaluation.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>

#include "core/foot_cleanup.h"
#include "core/motion_features.h"
#include "core/motion_metrics.h"
#include "models/eval_metrics.h"

namespace xmogen {

namespace {

using Samples = std::map<std::string, std::vector<double>>;

EvalRow rowOf(const std::string& name, const Samples& samples) {
  EvalRow row;
  row.name = name;
  for (const auto& [key, values] : samples) {
    const Interval i = confidenceInterval(values);
    row.cells[key] = {i.mean, i.half_width, i.n};
  }
  return row;
}

std::vector<std::string> captionsOf(const std::vector<EvalItem>& items) {
  std::vector<std::string> out;
  for (const EvalItem& it : items) out.push_back(it.caption);
  return out;
}

std::vector<MotionClip> realClipsOf(const std::vector<EvalItem>& items) {
  std::vector<MotionClip> out;
  for (const EvalItem& it : items) out.push_back(it.real);
  return out;
}

// The per-repeat seed of a metric's own randomness (batch shuffles, diversity pairs).
uint64_t repeatSeed(uint64_t seed, int repeat) { return seed * 1000003ull + repeat * 7919ull + 1; }

// Metrics every table shares, for motions `clips` judged against the items' captions.
void addEmbeddingMetrics(Samples& s, const torch::Tensor& text, const torch::Tensor& motion,
                         const torch::Tensor& reference, const EvalRunOptions& o, int repeat,
                         bool with_diversity) {
  const uint64_t seed = repeatSeed(o.items.seed, repeat);
  const RPrecision r = rPrecision(text, motion, o.rprecision_batch, seed);
  s["top1"].push_back(r.top1);
  s["top2"].push_back(r.top2);
  s["top3"].push_back(r.top3);
  const FrechetParts fid = frechetParts(motion, reference);
  s["fid"].push_back(fid.total());
  s["fid_mean"].push_back(fid.mean_term);
  s["mm_dist"].push_back(matchingDistance(text, motion));
  // diversity() draws pairs without replacement: at most N pairs from N motions.
  if (with_diversity)
    s["diversity"].push_back(diversity(
        motion, std::min<int>(o.diversity_pairs, static_cast<int>(motion.size(0))), seed ^ 0xd1ce));
}

// MME against the species' reference, skating pooled over all contact frames, penetration.
void addPhysicalMetrics(Samples& s, const std::vector<MotionClip>& clips,
                        const std::vector<EvalItem>& items) {
  double mme = 0, pen = 0, speed = 0, skating = 0;
  long contacts = 0;
  for (size_t i = 0; i < clips.size(); ++i) {
    mme += meanBoneLengthError(clips[i], items[i].reference);
    pen += floorPenetration(clips[i]);
    const FootSkating f = footSkating(clips[i], items[i].plan);
    speed += f.mean_contact_speed_mps * f.contact_frames;
    skating += f.skating_share * f.contact_frames;
    contacts += f.contact_frames;
  }
  const double n = static_cast<double>(std::max<size_t>(clips.size(), 1));
  s["mme"].push_back(mme / n);
  s["penetration"].push_back(pen / n);
  s["skate_speed"].push_back(contacts ? speed / contacts : 0.0);
  s["skate_share"].push_back(contacts ? skating / contacts : 0.0);
}

// MPJPE (root-relative) of reconstructions against the items' real clips, frame t of a
// reconstruction being frame t + offset of its clip.
void addReconstructionError(Samples& s, const std::vector<MotionClip>& clips,
                            const std::vector<EvalItem>& items, int offset) {
  double sum = 0;
  for (size_t i = 0; i < clips.size(); ++i)
    sum += rootRelativeJointError(clips[i], items[i].real, offset, items[i].reference);
  s["mpjpe"].push_back(sum / static_cast<double>(std::max<size_t>(clips.size(), 1)));
}

// addPhysicalMetrics for each species' clips on their own, into by_species[species].
void addPhysicalMetricsBySpecies(std::map<std::string, Samples>& by_species,
                                 const std::vector<MotionClip>& clips,
                                 const std::vector<EvalItem>& items) {
  std::map<std::string, std::pair<std::vector<MotionClip>, std::vector<EvalItem>>> groups;
  for (size_t i = 0; i < clips.size(); ++i) {
    auto& g = groups[items[i].species];
    g.first.push_back(clips[i]);
    g.second.push_back(items[i]);
  }
  for (const auto& [species, g] : groups)
    addPhysicalMetrics(by_species[species], g.first, g.second);
}

// The rows of addPhysicalMetricsBySpecies: "ROW / SPECIES", species in name order. Every repeat
// sees the same clips (only captions and crops change), so each species has one sample per
// repeat unless all its clips were skipped in one; its cells' n says so.
void appendSpeciesRows(EvalTable& table, const std::string& row_name,
                       const std::map<std::string, Samples>& by_species) {
  for (const auto& [species, samples] : by_species)
    table.rows.push_back(rowOf(row_name + " / " + species, samples));
}

uint64_t generationSeed(uint64_t seed, int repeat, size_t item, int draw = 0) {
  return (seed * 0x9E3779B97F4A7C15ull) ^ (static_cast<uint64_t>(repeat) << 40) ^
         (static_cast<uint64_t>(draw) << 24) ^ item;
}

// One generation per item (draw `draw`), in batches of generation_batch.
std::vector<MotionClip> generateFor(const XMoGenModel& model, const std::vector<EvalItem>& items,
                                    const EvalRunOptions& o, int repeat, int draw) {
  std::vector<MotionClip> out;
  const size_t batch = static_cast<size_t>(std::max(1, o.generation_batch));
  for (size_t first = 0; first < items.size(); first += batch) {
    std::vector<MotionRequest> requests;
    for (size_t i = first; i < std::min(items.size(), first + batch); ++i) {
      MotionRequest r;
      r.prompt = items[i].caption;
      r.species = items[i].species;
      r.frames = items[i].frames;
      r.seed = generationSeed(o.items.seed, repeat, i, draw);
      if (o.reference_skeleton) r.bones = items[i].reference;
      requests.push_back(r);
    }
    for (GeneratedMotion& g : model.generate(requests, o.settings))
      out.push_back(std::move(g.clip));
  }
  return out;
}

void checkOptions(const EvalRunOptions& o) {
  if (o.repeats < 1) throw std::invalid_argument("eval: expected --repeats >= 1");
  if (o.rprecision_batch < 2)
    throw std::invalid_argument("eval: expected an R-precision batch >= 2");
  if (o.multimodality_texts < 0 || o.multimodality_generations < 2 || o.multimodality_pairs < 1)
    throw std::invalid_argument(
        "eval: expected multimodality texts >= 0, generations >= 2, pairs >= 1");
}

}  // namespace

std::vector<EvalColumn> generationColumns(bool multimodality) {
  std::vector<EvalColumn> c{{"top1", "Top-1", 3, true, false},
                            {"top2", "Top-2", 3, true, false},
                            {"top3", "Top-3", 3, true, false},
                            {"fid", "FID", 3, false, false},
                            {"fid_mean", "FID:mean", 3, false, false},
                            {"mm_dist", "MM-Dist", 3, false, false},
                            {"diversity", "Diversity", 3, false, true},
                            {"mme", "MME(m)", 4, false, false},
                            {"skate_speed", "Skate(m/s)", 3, false, true},
                            {"skate_share", "SkateShare", 3, false, true},
                            {"penetration", "Pen(m)", 4, false, false}};
  if (multimodality) c.push_back({"multimodality", "MModality", 3, true, false});
  return c;
}

std::vector<EvalColumn> compressorColumns() {
  return {{"top1", "Top-1", 3, true, false},         {"fid", "FID", 3, false, false},
          {"fid_mean", "FID:mean", 3, false, false}, {"mm_dist", "MM-Dist", 3, false, false},
          {"mme", "MME(m)", 4, false, false},        {"mpjpe", "MPJPE(m)", 4, false, false}};
}

EvalTable evaluateGeneration(const Dataset& data, const Evaluator& evaluator,
                             const std::vector<NamedModel>& models, const EvalRunOptions& options,
                             const EvalProgress& progress) {
  checkOptions(options);
  const auto start = std::chrono::steady_clock::now();
  EvalRunOptions o = options;
  // Lengths every model can generate.
  for (const NamedModel& m : models) {
    if (!m.model) continue;
    o.items.min_frames = std::max(o.items.min_frames, m.model->minFrames());
    o.items.max_frames = std::min(o.items.max_frames, m.model->maxFrames());
  }
  if (o.items.max_frames < o.items.min_frames)
    throw std::invalid_argument("eval: the models share no frame range");
  const std::vector<std::string> ids = evalClipIds(data, o.items);
  EvalTable table;
  table.title = "Generation";
  table.split = o.items.split;
  table.repeats = o.repeats;
  const bool mm = o.multimodality_texts > 0;
  table.columns = generationColumns(mm);

  const std::vector<EvalItem> reference_items = evalItems(data, ids, kReferenceRepeat, o.items);
  if (reference_items.size() < 2)
    throw std::runtime_error(data.dir().string() + ": fewer than 2 usable test clips in split '" +
                             o.items.split + "'");
  const torch::Tensor reference = evaluator.embedMotions(realClipsOf(reference_items));

  Samples real;
  std::vector<Samples> rows(models.size());
  std::map<std::string, Samples> real_by_species;
  std::vector<std::map<std::string, Samples>> rows_by_species(models.size());
  const int steps = o.repeats * static_cast<int>(1 + models.size());
  int done = 0;
  for (int r = 0; r < o.repeats; ++r) {
    const std::vector<EvalItem> items = evalItems(data, ids, r, o.items, &table.skipped);
    table.items = static_cast<int>(items.size());
    const torch::Tensor text = evaluator.embedTexts(captionsOf(items));
    const std::vector<MotionClip> real_clips = realClipsOf(items);
    if (progress) progress("repeat " + std::to_string(r + 1) + ": real motions", done, steps);
    addEmbeddingMetrics(real, text, evaluator.embedMotions(real_clips), reference, o, r, true);
    addPhysicalMetrics(real, real_clips, items);
    if (o.by_species) addPhysicalMetricsBySpecies(real_by_species, real_clips, items);
    ++done;
    for (size_t m = 0; m < models.size(); ++m) {
      if (!models[m].model) {
        ++done;
        continue;
      }
      if (progress)
        progress("repeat " + std::to_string(r + 1) + ": " + models[m].name, done, steps);
      const std::vector<MotionClip> clips = generateFor(*models[m].model, items, o, r, 0);
      addEmbeddingMetrics(rows[m], text, evaluator.embedMotions(clips), reference, o, r, true);
      addPhysicalMetrics(rows[m], clips, items);
      if (o.by_species) addPhysicalMetricsBySpecies(rows_by_species[m], clips, items);
      if (mm) {
        // K generations of each of the first T items: (T, K, D) embeddings.
        const size_t t = std::min(items.size(), static_cast<size_t>(o.multimodality_texts));
        const std::vector<EvalItem> mm_items(items.begin(), items.begin() + t);
        std::vector<torch::Tensor> draws;
        for (int k = 0; k < o.multimodality_generations; ++k)
          draws.push_back(
              evaluator.embedMotions(generateFor(*models[m].model, mm_items, o, r, k + 1)));
        rows[m]["multimodality"].push_back(multimodality(
            torch::stack(draws, 1), std::min(o.multimodality_pairs, o.multimodality_generations),
            repeatSeed(o.items.seed, r) ^ 0x33));
      }
      ++done;
    }
  }
  table.rows.push_back(rowOf("Real", real));
  for (size_t m = 0; m < models.size(); ++m) {
    EvalRow row =
        models[m].model ? rowOf(models[m].name, rows[m]) : EvalRow{models[m].name, {}, {}};
    row.note = models[m].note;
    table.rows.push_back(row);
  }
  if (o.by_species) {
    appendSpeciesRows(table, "Real", real_by_species);
    for (size_t m = 0; m < models.size(); ++m)
      if (models[m].model) appendSpeciesRows(table, models[m].name, rows_by_species[m]);
  }
  table.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return table;
}

EvalTable evaluateCompressors(const Dataset& data, const Evaluator& evaluator,
                              const std::vector<NamedCodec>& codecs, const EvalRunOptions& options,
                              const EvalProgress& progress) {
  checkOptions(options);
  const auto start = std::chrono::steady_clock::now();
  EvalRunOptions o = options;
  // Clips of at least 2 tokens; a reconstruction is 4L frames (frames 1..4L of the crop).
  o.items.min_frames = std::max(o.items.min_frames, 12);
  const std::vector<std::string> ids = evalClipIds(data, o.items);
  EvalTable table;
  table.title = "Compressors (reconstruction)";
  table.split = o.items.split;
  table.repeats = o.repeats;
  table.columns = compressorColumns();
  const std::vector<EvalItem> reference_items = evalItems(data, ids, kReferenceRepeat, o.items);
  const torch::Tensor reference = evaluator.embedMotions(realClipsOf(reference_items));

  Samples real;
  std::vector<Samples> rows(codecs.size());
  const int steps = o.repeats * static_cast<int>(1 + codecs.size());
  int done = 0;
  for (int r = 0; r < o.repeats; ++r) {
    std::vector<EvalItem> items = evalItems(data, ids, r, o.items, &table.skipped);
    table.items = static_cast<int>(items.size());
    const torch::Tensor text = evaluator.embedTexts(captionsOf(items));
    if (progress) progress("repeat " + std::to_string(r + 1) + ": real motions", done++, steps);
    addEmbeddingMetrics(real, text, evaluator.embedMotions(realClipsOf(items)), reference, o, r,
                        false);
    addPhysicalMetrics(real, realClipsOf(items), items);
    addReconstructionError(real, realClipsOf(items), items, 0);
    for (size_t c = 0; c < codecs.size(); ++c) {
      if (!codecs[c].codec) {
        ++done;
        continue;
      }
      if (progress)
        progress("repeat " + std::to_string(r + 1) + ": " + codecs[c].name, done, steps);
      MotionCodec& codec = *codecs[c].codec;
      std::vector<MotionClip> clips;
      for (const EvalItem& it : items) {
        const torch::Tensor latents = codec.encodeClip(it.real);
        if (codecs[c].as_generated) {
          // All 4L frames, from the real clip's root start (generation starts at the origin:
          // only the placement differs).
          clips.push_back(decodeAsGenerated(codec, latents, it.reference, it.plan, o.settings, -1,
                                            rootStartOf(it.real, 0)));
          continue;
        }
        // Decoded features -> positions, without enforcing the skeleton (see the header).
        torch::Tensor rows_out;
        {
          c10::InferenceMode guard;
          rows_out = codec.ae()->decode(latents.unsqueeze(0)).squeeze(0).contiguous();
        }
        MotionFeatures f(static_cast<int>(rows_out.size(0)));
        std::copy(rows_out.data_ptr<float>(), rows_out.data_ptr<float>() + rows_out.numel(),
                  f.values.begin());
        codec.stats().denormalize(f);
        clips.push_back(decodeFeatures(f, rootStartOf(it.real, 0)));
      }
      addEmbeddingMetrics(rows[c], text, evaluator.embedMotions(clips), reference, o, r, false);
      addPhysicalMetrics(rows[c], clips, items);
      addReconstructionError(rows[c], clips, items, 1);  // decoded frame t is the clip's t + 1
      ++done;
    }
  }
  table.rows.push_back(rowOf("Real", real));
  for (size_t c = 0; c < codecs.size(); ++c) {
    EvalRow row =
        codecs[c].codec ? rowOf(codecs[c].name, rows[c]) : EvalRow{codecs[c].name, {}, {}};
    row.note = codecs[c].note;
    table.rows.push_back(row);
  }
  table.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return table;
}

}  // namespace xmogen
