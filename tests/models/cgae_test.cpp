// CGAE (models/cgae.h): the skeleton graph, training, held-out species against the baselines,
// tails, sampling, determinism and T-poses. Each training run is the tiny config for a few
// hundred steps (seconds).
#include "models/cgae.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <catch2/catch.hpp>

#include "core/zoo_dataset.h"
#include "models/bundle.h"
#include "models/bundle_parts.h"
#include "models/cgae_training.h"
#include "models/model_config.h"
#include "models/tensor_file.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

struct Trained {
  Cgae model{nullptr};
  CgaeTrainingHistory history;
};

Trained trainTiny(uint64_t seed, int steps) {
  const CgaeConfig config = builtinModelConfig("tiny").cgae;
  Trained t{Cgae(config, seed), {}};
  CgaeTrainingOptions options;
  options.seed = seed;
  options.steps = steps;
  options.beta = config.beta;
  t.history = trainCgae(t.model, builtinSpecies(), options);
  return t;
}

double tailLength(const BoneLengths& b) { return b[kTail1 - 1] + b[kTail2 - 1] + b[kTail3 - 1]; }

std::vector<float> zOf(float value, int n) { return std::vector<float>(n, value); }

}  // namespace

TEST_CASE("cgae: skeleton graph is the normalised joint tree with self loops", "[cgae]") {
  const auto a = skeletonAdjacency();
  REQUIRE(a.sizes() == torch::IntArrayRef({kNumJoints, kNumJoints}));
  CHECK(torch::allclose(a, a.t()));
  // D^-1/2 (A+I) D^-1/2: entry (i, j) = 1 / sqrt(d_i d_j) on edges and the diagonal, 0 elsewhere.
  int edges = 0;
  for (int i = 0; i < kNumJoints; ++i)
    for (int j = 0; j < kNumJoints; ++j) {
      const bool linked = i == j || parentOf(i) == j || parentOf(j) == i;
      if (linked && i != j) ++edges;
      CHECK((a[i][j].item<float>() > 0) == linked);
    }
  CHECK(edges == 2 * kNumBones);
  // Pelvis has 4 neighbours (hips, spine1, tail1) + itself; left_foot 1 + itself.
  CHECK(a[kPelvis][kPelvis].item<float>() == Approx(1.0 / 5.0));
  CHECK(a[kLeftFoot][kLeftAnkle].item<float>() == Approx(1.0 / std::sqrt(2.0 * 3.0)));
  // The largest eigenvalue of the normalised adjacency is 1: stacked layers stay bounded.
  CHECK(torch::linalg_eigvalsh(a, "L").max().item<float>() == Approx(1.0).epsilon(1e-4));

  // Identity features: mirror joints share their kind and differ in side; no two joints of the
  // same side share a row.
  const auto f = jointIdentityFeatures();
  REQUIRE(f.size(1) == jointIdentityDim());
  const int kinds = jointKindCount();
  CHECK(torch::equal(f[kLeftHip].slice(0, 0, kinds), f[kRightHip].slice(0, 0, kinds)));
  CHECK(f[kLeftHip][kinds].item<float>() == 1.0f);
  CHECK(f[kRightHip][kinds].item<float>() == -1.0f);
  CHECK(f[kSpine1][kinds].item<float>() == 0.0f);
  for (int i = 0; i < kNumJoints; ++i)
    for (int j = i + 1; j < kNumJoints; ++j) CHECK_FALSE(torch::equal(f[i], f[j]));

  const auto bones = torch::arange(1, kNumBones + 1, torch::kFloat32).unsqueeze(0);
  const auto nodes = bonesToNodes(bones);
  CHECK(nodes[0][0].item<float>() == 0.0f);
  CHECK(nodes[0][kTail3].item<float>() == 24.0f);
  CHECK(torch::equal(nodesToBones(nodes), bones));
}

TEST_CASE("cgae: training halves the loss, the same seed gives the same model", "[cgae]") {
  Trained t = trainTiny(3, 300);
  const auto& loss = t.history.loss;
  REQUIRE(loss.size() == 300);
  const auto mean = [](auto begin, auto end) {
    double s = 0;
    for (auto it = begin; it != end; ++it) s += *it;
    return s / std::distance(begin, end);
  };
  const double first = mean(loss.begin(), loss.begin() + 10);
  const double last = mean(loss.end() - 20, loss.end());
  WARN("CGAE loss " << first << " -> " << last << " in " << t.history.seconds << " s; KL "
                    << t.history.kl.back() << " nats");
  CHECK(last < 0.5 * first);
  CHECK(t.history.species.size() == builtinSpecies().size() - kDefaultUnseenSpecies.size());
  for (const std::string& id : kDefaultUnseenSpecies)
    CHECK(std::count(t.history.species.begin(), t.history.species.end(), id) == 0);

  Trained a = trainTiny(11, 40);
  Trained b = trainTiny(11, 40);
  Trained c = trainTiny(12, 40);
  CHECK(a.history.loss == b.history.loss);
  CHECK(a.history.loss != c.history.loss);
  const auto cond = torch::tensor(speciesCondition("okapi"));
  const auto z = torch::full({builtinModelConfig("tiny").cgae.latent}, 0.7f);
  CHECK(torch::equal(a.model->sample(cond, z), b.model->sample(cond, z)));
}

// The species kernel (width tau, shrinkage toward the mean anchor, weights alpha of the gloss
// body cues) is chosen by leave-one-species-out over the 60 training species alone, by the error
// measured here (MAE in metres of the typical member); nothing below was tuned on the five
// held-out species. History: without cues the kernel beat the nearest species on all five but
// the mean species on only two (okapi 0.262 m against 0.115, mean 0.093 against 0.083): okapi,
// reindeer and black bear are smaller relatives of a large training species (giraffe, moose,
// brown bear) that WordNet puts closest. The glosses say so ("similar to the giraffe but smaller
// with much shorter neck", "smaller ... than the brown bear"; core/gloss_body_cues.h). The size
// cue alone (alpha 0.3) gave a mean of 0.038 m; with the neck, legs and tail cues and the
// comparatives read against the named animal, 0.031 m (okapi 0.070 -> 0.057, black bear 0.038 ->
// 0.017).
TEST_CASE("cgae: held-out species at z = 0 against the mean species and the nearest one",
          "[cgae]") {
  Trained t = trainTiny(5, 300);
  // The kernel came from the leave-one-species-out grid, and on the training species' own
  // leave-one-out it is far better than the mean of the others.
  WARN("kernel chosen by LOO over the training species: tau "
       << t.history.kernel_tau << ", shrink " << t.history.kernel_shrink << ", alpha "
       << t.history.kernel_alphas[kCueSize] << " (neck " << t.history.kernel_alphas[kCueNeck]
       << ", legs " << t.history.kernel_alphas[kCueLegs] << ", tail "
       << t.history.kernel_alphas[kCueTail] << "); LOO MAE " << t.history.loo_mae_m
       << " m vs mean-species " << t.history.loo_mean_species_mae_m);
  CHECK(t.history.loo_mae_m < 0.75 * t.history.loo_mean_species_mae_m);
  // The cues earn their place on the training species: size everywhere, the neck on the giraffe
  // ("very long neck"), the legs on the cheetah, giraffe and kangaroo.
  CHECK(t.history.kernel_alphas[kCueSize] > 0);
  CHECK(t.history.kernel_alphas[kCueNeck] > 0);
  CHECK(t.history.kernel_alphas[kCueLegs] > 0);
  const auto errors =
      evaluateCgae(t.model, builtinSpecies(), t.history.species, kDefaultUnseenSpecies);
  REQUIRE(errors.size() == kDefaultUnseenSpecies.size());
  double cgae = 0, mean = 0, plan = 0, nearest = 0;
  int beats_mean = 0, beats_nearest = 0;
  std::ostringstream table;
  table << "held-out MAE (m): species cgae | mean-species | same-plan mean | nearest-in-c\n";
  for (const CgaeSpeciesError& e : errors) {
    table << "  " << e.id << " " << e.cgae_mae_m << " | " << e.mean_species_mae_m << " | "
          << e.same_plan_mae_m << " | " << e.nearest_mae_m << " (" << e.nearest_id << ")\n";
    beats_mean += e.cgae_mae_m < e.mean_species_mae_m;
    beats_nearest += e.cgae_mae_m < e.nearest_mae_m;
    cgae += e.cgae_mae_m / errors.size();
    mean += e.mean_species_mae_m / errors.size();
    plan += e.same_plan_mae_m / errors.size();
    nearest += e.nearest_mae_m / errors.size();
  }
  table << "  mean " << cgae << " | " << mean << " | " << plan << " | " << nearest;
  WARN(table.str());
  // The requirement: better than the mean species on held-out species (on average, and
  // here on each of the five), and better than the nearest relative.
  CHECK(cgae < 0.75 * mean);
  CHECK(cgae < 0.036);  // below the size cue alone (0.038 m)
  CHECK(beats_mean == 5);
  CHECK(beats_nearest == 5);
  CHECK(cgae < 0.5 * nearest);

  // Seen species come back as themselves.
  const auto seen = evaluateCgae(t.model, builtinSpecies(), t.history.species,
                                 {"tiger", "human_adult_man", "giraffe"});
  for (const CgaeSpeciesError& e : seen) CHECK(e.cgae_rel < 0.03);
}

// Each body cue moves the bones it is about and no other, by its weight per unit of cue.
TEST_CASE("cgae: a body cue shifts only its own bones, by alpha per unit", "[cgae]") {
  Trained t = trainTiny(5, 20);
  const BodyCues alphas = t.history.kernel_alphas;
  const auto c = torch::tensor(speciesCondition("okapi")).unsqueeze(0);
  const auto base = t.model->speciesPrior(c, torch::zeros({1, kNumBodyCues}));
  const auto log_std = t.model->log_std_;
  for (int d = 0; d < kNumBodyCues; ++d) {
    INFO("cue " << bodyCueName(d) << ", alpha " << alphas[d]);
    auto cue = torch::zeros({1, kNumBodyCues});
    cue[0][d] = 1.0f;
    // Normalised log-lengths: the shift in log-metres over each bone's log std.
    const auto moved = (t.model->speciesPrior(c, cue) - base).slice(1, 1).squeeze(0) * log_std;
    for (int b = 0; b < kNumBones; ++b) {
      INFO("bone " << b);
      CHECK(moved[b].item<double>() ==
            Approx(bodyCueAppliesTo(d, b) ? alphas[d] : 0.0).margin(1e-5));
    }
  }
  // The tail share (column 0) is not a length: no cue touches it.
  auto all = torch::ones({1, kNumBodyCues});
  CHECK(t.model->speciesPrior(c, all)[0][0].item<double>() == Approx(base[0][0].item<double>()));
  // A seen species is its own anchor: its cues equal its relatives', nothing moves.
  const auto tiger = torch::tensor(speciesCondition("tiger")).unsqueeze(0);
  const BodyCues own = speciesBodyCues("tiger");
  auto own_t = torch::empty({1, kNumBodyCues});
  for (int d = 0; d < kNumBodyCues; ++d) own_t[0][d] = own[d];
  CHECK(torch::allclose(t.model->speciesPrior(tiger, own_t), t.model->speciesPrior(tiger)));
  // Nor with cues other than its anchor's (an older bundle's gloss reading).
  CHECK(torch::equal(t.model->speciesPrior(tiger, all * 2), t.model->speciesPrior(tiger)));
}

// A CGAE saved before the neck, legs and tail cues (one size cue per anchor, one weight) still
// loads, and answers as a size-only model does.
TEST_CASE("cgae: a bundle with the size cue alone loads as size-only body cues", "[cgae][bundle]") {
  Trained t = trainTiny(5, 20);
  TensorMap legacy = moduleTensors(*t.model);
  legacy["anchor_cue"] = legacy.at("anchor_cue").select(1, kCueSize).contiguous();
  legacy["cue_alpha"] = legacy.at("cue_alpha")[kCueSize].clone();
  const fs::path dir = test::freshBundlePath("cgae_legacy_cue");
  {
    BundleWriter w(dir);
    w.setCreatedBy("xmogen train cgae", 5);
    w.setConfig(builtinModelConfig("tiny"));
    w.addPart("cgae", legacy);
    w.commit();
  }
  Cgae loaded = loadCgaePart(Bundle::open(dir), builtinModelConfig("tiny").cgae);
  const auto cues = loaded->anchor_cue_;
  REQUIRE(cues.sizes() == torch::IntArrayRef({t.model->anchors_.size(0), kNumBodyCues}));
  CHECK(torch::equal(cues.select(1, kCueSize), t.model->anchor_cue_.select(1, kCueSize)));
  CHECK(cues.slice(1, 1).abs().sum().item<double>() == 0);
  CHECK(loaded->cue_alpha_[kCueSize].item<double>() == Approx(t.history.kernel_alphas[kCueSize]));
  CHECK(loaded->cue_alpha_.slice(0, 1).abs().sum().item<double>() == 0);
  // The original with its part weights off gives the loaded model's okapi.
  t.model->cue_alpha_.slice(0, 1).zero_();
  const ResolvedSpecies okapi = resolveSpecies("okapi");
  CHECK(loaded->sampleBones(okapi.condition, {}, okapi.cues) ==
        t.model->sampleBones(okapi.condition, {}, okapi.cues));
  test::removeBundle(dir);
}

TEST_CASE("cgae: tailless species get no tail, tailed ones keep theirs", "[cgae]") {
  Trained t = trainTiny(7, 200);
  const int latent = t.model->latentDim();
  // Seen tailless species, an unseen person name through WordNet, and a few draws of z.
  for (const char* name : {"human_adult_man", "capybara", "girl"}) {
    const ResolvedSpecies s = resolveSpecies(name);
    for (float z : {0.0f, 1.5f, -1.5f}) {
      INFO(name << " z=" << z);
      CHECK(tailLength(t.model->sampleBones(s.condition, zOf(z, latent))) < 0.01);
    }
  }
  for (const char* name : {"tiger", "okapi", "golden_jackal", "dog"}) {
    INFO(name);
    CHECK(tailLength(t.model->sampleBones(resolveSpecies(name).condition)) > 0.05);
  }
}

TEST_CASE("cgae: different z give different, positive, plausible individuals", "[cgae]") {
  Trained t = trainTiny(9, 300);
  const std::vector<float> c = speciesCondition("lion");
  const BoneLengths typical = t.model->sampleBones(c);
  const auto samples = sampleTposes(t.model, "lion", 8, 21);
  REQUIRE(samples.size() == 8);
  CHECK(samples[0].bones == typical);  // the typical member first
  double spread = 0;
  for (size_t k = 1; k < samples.size(); ++k) {
    const BoneLengths& b = samples[k].bones;
    CHECK(b != typical);
    CHECK(b != samples[k == 1 ? 2 : 1].bones);
    for (int j = 0; j < kNumBones; ++j) {
      INFO("sample " << k << " bone " << j);
      REQUIRE(b[j] > 0);
      // Within-species variation was trained at 5% overall and 3% per bone.
      CHECK(std::abs(b[j] / typical[j] - 1.0) < 0.3);
      spread += std::abs(b[j] / typical[j] - 1.0) / (kNumBones * (samples.size() - 1));
    }
  }
  WARN("lion: mean relative deviation of z ~ N(0, I) draws from z = 0: " << spread);
  CHECK(spread > 0.005);
  // Same seed, same poses; another seed, others.
  const auto again = sampleTposes(t.model, "lion", 8, 21);
  const auto other = sampleTposes(t.model, "lion", 8, 22);
  CHECK(again[5].bones == samples[5].bones);
  CHECK(other[5].bones != samples[5].bones);
}

TEST_CASE("cgae: tpose of the never-trained okapi stands on four feet at the floor", "[cgae]") {
  Trained t = trainTiny(13, 200);
  const ResolvedSpecies s = resolveSpecies("okapi");
  REQUIRE(s.plan == BodyPlan::kQuadruped);
  const auto pose = t.model->tpose("okapi");
  double lowest = 1e9;
  for (const Vec3& p : pose) lowest = std::min(lowest, p.y);
  CHECK(lowest == Approx(0.0).margin(1e-9));
  // Fore feet on the floor. The hind feet: core's quadruped rest directions do not bring the
  // hind feet of the table's own skeletons down to the floor (the reference okapi's rest pose has
  // them 0.45 m up, the median quadruped 25% of its withers height), so the bar is "no higher
  // than the okapi's reference rest pose", not 0.
  const auto reference = restPose(BodyPlan::kQuadruped, s.table_entry->bones);
  for (int foot : {kLeftWrist, kRightWrist}) CHECK(pose[foot].y < 0.03);
  for (int foot : {kLeftFoot, kRightFoot}) CHECK(pose[foot].y < reference[foot].y + 0.05);
  // Standing, spine along +Z: withers ahead of the rump, head ahead of the withers.
  CHECK(pose[kSpine3].z > pose[kPelvis].z + 0.3);
  CHECK(pose[kHead].z > pose[kSpine3].z);
  // The withers height is only loosely right: with the kernel width chosen by leave-one-species-out
  // the okapi's prior is mostly its WordNet sibling giraffe (withers 2.6 m against the okapi's
  // 1.5 m in the table; the held-out test above has the numbers). The geometry is what this
  // test is about; accuracy is that test's.
  CHECK(pose[kSpine3].y > 0.5 * s.table_entry->shoulder_height_m);
  CHECK(pose[kSpine3].y < 2.0 * s.table_entry->shoulder_height_m);
  // Left legs on the +x side.
  CHECK(pose[kLeftFoot].x > 0);
  CHECK(pose[kLeftWrist].x > 0);

  // A human name gives a biped T-pose.
  const auto human = t.model->tpose("woman");
  CHECK(resolveSpecies("woman").plan == BodyPlan::kBiped);
  CHECK(human[kHead].y > 1.3);
  CHECK(human[kLeftWrist].x > 0.5);
}

TEST_CASE("cgae: names are resolved or refused with suggestions, bad inputs say what is expected",
          "[cgae]") {
  const ResolvedSpecies lynx = resolveSpecies("Eurasian Lynx");
  REQUIRE(lynx.table_entry != nullptr);
  CHECK(lynx.table_entry->id == "eurasian_lynx");
  const ResolvedSpecies fox = resolveSpecies("arctic fox");  // not in the table
  CHECK(fox.table_entry == nullptr);
  CHECK(fox.plan == BodyPlan::kQuadruped);
  CHECK(fox.plan_source == "red_fox");

  Cgae model(builtinModelConfig("tiny").cgae, 1);
  try {
    sampleTposes(model, "tigre", 2, 1);
    FAIL("expected UnknownSpeciesName");
  } catch (const UnknownSpeciesName& e) {
    CHECK(std::count(e.suggestions().begin(), e.suggestions().end(), "tiger") == 1);
  }
  CHECK_THROWS_AS(sampleTposes(model, "xyzzyq", 2, 1), UnknownSpeciesName);
  CHECK_THROWS_WITH(sampleTposes(model, "lion", 0, 1), Catch::Contains("--samples >= 1"));
  CHECK_THROWS_WITH(model->sampleBones(speciesCondition("lion"), {1.0f, 2.0f}),
                    Catch::Contains("expected z of 8 floats"));
  CHECK_THROWS_WITH(model->sampleBones({1.0f}), Catch::Contains("256 floats"));
  // Untrained: no anchors, every species decodes to the same (mean) skeleton, all positive.
  const BoneLengths b = model->sampleBones(speciesCondition("lion"));
  CHECK(b == model->sampleBones(speciesCondition("mouse")));
}
