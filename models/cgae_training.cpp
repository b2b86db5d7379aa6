#include "models/cgae_training.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/gloss_body_cues.h"
#include "core/zoo_dataset.h"

namespace xmogen {

namespace {

torch::Tensor bonesTensor(const std::vector<BoneLengths>& rows) {
  auto t = torch::empty({static_cast<int64_t>(rows.size()), kNumBones}, torch::kFloat32);
  auto a = t.accessor<float, 2>();
  for (size_t i = 0; i < rows.size(); ++i)
    for (int j = 0; j < kNumBones; ++j) a[i][j] = static_cast<float>(rows[i][j]);
  return t;
}

double maeOf(const BoneLengths& a, const BoneLengths& b) {
  double s = 0;
  for (int j = 0; j < kNumBones; ++j) s += std::abs(a[j] - b[j]);
  return s / kNumBones;
}

double relOf(const BoneLengths& predicted, const BoneLengths& truth) {
  double s = 0;
  int n = 0;
  for (int j = 0; j < kNumBones; ++j) {
    if (truth[j] <= 0) continue;
    s += std::abs(predicted[j] - truth[j]) / truth[j];
    ++n;
  }
  return n ? s / n : 0.0;
}

BoneLengths meanBones(const std::vector<const Species*>& rows) {
  BoneLengths m{};
  for (const Species* s : rows)
    for (int j = 0; j < kNumBones; ++j) m[j] += s->bones[j] / rows.size();
  return m;
}

}  // namespace

CgaeKernelChoice chooseSpeciesKernel(const torch::Tensor& anchors,
                                     const torch::Tensor& anchor_bones,
                                     const torch::Tensor& log_mean, const torch::Tensor& log_std,
                                     double tau_given, double shrink_given,
                                     const torch::Tensor& anchor_cues, double alpha_given) {
  TORCH_CHECK(anchors.dim() == 2 && anchors.size(0) >= 2 && anchor_bones.size(0) == anchors.size(0),
              "chooseSpeciesKernel: expected >= 2 anchors with one bone row each");
  torch::NoGradGuard no_grad;
  const int64_t k = anchors.size(0);
  const auto bones = anchor_bones.to(torch::kFloat32);
  const auto exists = existingBoneMask(bones);
  const auto log_b = torch::log(bones.clamp_min(1e-6));
  const auto normalised = exists * (log_b - log_mean) / log_std;
  const auto tail = exists.select(1, kTail1 - 1).unsqueeze(1);
  const auto prior_table = torch::cat({tail, normalised}, 1);  // as Cgae's anchor prior
  const auto tail_bones = tailBoneMask();
  const auto mirror = mirrorBoneIndex();
  const auto cosine = anchors.matmul(anchors.t());
  const auto self = torch::eye(k, torch::kBool);
  const auto others = (1 - torch::eye(k)) / static_cast<double>(k - 1);
  const auto cues = anchor_cues.defined()
                        ? anchor_cues.to(torch::kFloat32).reshape({k, kNumBodyCues})
                        : torch::zeros({k, kNumBodyCues});
  const auto cue_bones = bodyCueBoneMask();
  // For one (tau, shrink): the decoder's prior of each species from the others in log-metres
  // before the cues, its cue difference from those relatives, and its tail gate.
  struct Loo {
    torch::Tensor log_bones, cue_diff, keep;
  };
  const auto looOf = [&](double tau, double shrink) {
    auto w = torch::softmax((cosine * tau).masked_fill(self, -1e9), 1);
    w = (1 - shrink) * w + shrink * others;
    const auto prior = w.matmul(prior_table);
    const auto has_tail = (prior.select(1, 0) > 0.5).to(torch::kFloat32).unsqueeze(1);
    return Loo{log_mean + log_std * prior.slice(1, 1), cues - w.matmul(cues),
               1 - tail_bones + tail_bones * has_tail};
  };
  // MAE in metres against the reference bones, with the cues shifted as Cgae::speciesPrior does.
  const auto errorOf = [&](const Loo& l, const BodyCues& alphas) {
    auto a = torch::empty({kNumBodyCues});
    for (int d = 0; d < kNumBodyCues; ++d) a[d] = alphas[d];
    auto lb = l.log_bones + (l.cue_diff * a).matmul(cue_bones);
    lb = 0.5 * (lb + lb.index_select(1, mirror));
    return (torch::exp(lb) * l.keep - bones).abs().mean().item<double>();
  };
  std::vector<double> taus{1, 2, 3, 4, 6, 8, 10, 12, 16, 20, 24, 32, 48, 64};
  std::vector<double> shrinks{0, 0.05, 0.1, 0.2, 0.3, 0.5};
  std::vector<double> size_alphas{0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8};
  // A part's cue is about a few bones, where the glosses that name it speak of a giraffe's neck or
  // a kangaroo's tail: its weight needs a wider range.
  std::vector<double> part_alphas{0, 0.25, 0.5, 0.75, 1, 1.25, 1.5, 2, 2.5, 3};
  if (tau_given > 0) taus = {tau_given};
  if (shrink_given >= 0) shrinks = {shrink_given};
  if (alpha_given >= 0) size_alphas = part_alphas = {alpha_given};
  if (!anchor_cues.defined()) size_alphas = part_alphas = {0};
  CgaeKernelChoice best;
  best.loo_mae_m = std::numeric_limits<double>::infinity();
  for (double tau : taus)
    for (double shrink : shrinks) {
      const Loo l = looOf(tau, shrink);
      for (double size_alpha : size_alphas) {
        // The part cues are about disjoint bones, so given the size weight each is chosen on its
        // own (the first on ties: 0 unless the cue helps).
        BodyCues alphas{};
        alphas[kCueSize] = size_alpha;
        for (int d = 0; d < kNumBodyCues; ++d) {
          if (d == kCueSize) continue;
          double best_part = std::numeric_limits<double>::infinity();
          BodyCues trial = alphas;
          for (double a : part_alphas) {
            trial[d] = a;
            const double e = errorOf(l, trial);
            if (e < best_part) {
              best_part = e;
              alphas[d] = a;
            }
          }
        }
        const double e = errorOf(l, alphas);
        if (e < best.loo_mae_m) best = {tau, shrink, alphas, e, 0};
      }
    }
  // Mean of the other species, in metres (the baseline the held-out test compares against).
  const auto mean_others = others.matmul(bones);
  best.loo_mean_species_mae_m = (mean_others - bones).abs().mean().item<double>();
  return best;
}

BoneLengths sampleIndividual(const Species& species, Rng& rng, double scale_sd, double bone_sd) {
  const double scale = std::max(0.5, rng.normal(1.0, scale_sd));
  BoneLengths b{};
  // Mirror pairs share one factor: draw for the left/midline bone, copy to its mirror.
  std::array<double, kNumBones> factor{};
  factor.fill(-1.0);
  for (int j = 1; j < kNumJoints; ++j) {
    const int m = jointTable()[j].mirror;
    factor[j - 1] = factor[m - 1] > 0 ? factor[m - 1] : std::max(0.5, rng.normal(1.0, bone_sd));
  }
  for (int i = 0; i < kNumBones; ++i) b[i] = species.bones[i] * scale * factor[i];
  return b;
}

CgaeTrainingSet prepareCgaeTraining(Cgae& model, const SpeciesTable& table,
                                    const CgaeTrainingOptions& options, Rng& rng) {
  if (options.batch < 1) throw std::invalid_argument("trainCgae: expected batch >= 1");
  std::vector<std::string> held_out = options.held_out;
  if (held_out.empty() && options.use_default_held_out) held_out = kDefaultUnseenSpecies;
  for (const std::string& id : held_out)
    if (!table.find(id))
      throw std::invalid_argument("trainCgae: held-out species '" + id +
                                  "' is not in the species table");

  CgaeTrainingSet set;
  std::vector<std::vector<float>> conditions;
  std::vector<float> cues;  // K rows of kNumBodyCues
  for (const Species& s : table.all()) {
    if (std::find(held_out.begin(), held_out.end(), s.id) != held_out.end()) continue;
    set.species.push_back(&s);
    conditions.push_back(speciesCondition(s.wordnet_lemma));
    for (double cue : speciesBodyCues(s.wordnet_lemma)) cues.push_back(static_cast<float>(cue));
    set.ids.push_back(s.id);
  }
  if (set.species.empty()) throw std::invalid_argument("trainCgae: no species left to train on");
  // The prior of a species it never saw blends the species it trained on, with a kernel chosen
  // by leaving one of them out at a time: that needs two at least.
  if (set.species.size() < 2)
    throw std::invalid_argument(
        "trainCgae: the species prior needs at least 2 species to train on, the dataset's table "
        "has " +
        std::to_string(set.species.size()) + " (" + set.ids.front() +
        ") outside test_unseen: train cgae on the zoo (xmogen data synth) or a merge with it, "
        "or fine-tune from the shipped model (train ae|mcm|gen --init, which keeps its cgae)");

  // Bone statistics from a fixed pool of individuals (8 per species), bones that exist only.
  {
    std::vector<BoneLengths> pool;
    for (const Species* s : set.species)
      for (int k = 0; k < 8; ++k)
        pool.push_back(sampleIndividual(*s, rng, options.scale_sd, options.bone_sd));
    const auto b = bonesTensor(pool);
    const auto exists = existingBoneMask(b);
    const auto log_b = torch::log(b.clamp_min(1e-6)) * exists;
    const auto n = exists.sum(0).clamp_min(1);
    const auto mean = log_b.sum(0) / n;
    const auto var = ((log_b - mean) * exists).pow(2).sum(0) / n;
    model->setBoneStatistics(mean, var.sqrt().clamp_min(0.05));
  }

  // All conditions as one table, so a batch is one index_select (building 64 small tensors per
  // step cost more than the model's forward pass).
  std::vector<torch::Tensor> anchors;
  std::vector<BoneLengths> reference;
  for (size_t k = 0; k < set.species.size(); ++k) {
    anchors.push_back(torch::tensor(conditions[k], torch::kFloat32));
    reference.push_back(set.species[k]->bones);
  }
  set.conditions = torch::stack(anchors);
  set.body_cues = torch::tensor(cues, torch::kFloat32).reshape({-1, kNumBodyCues});
  const auto reference_bones = bonesTensor(reference);
  const CgaeKernelChoice kernel = chooseSpeciesKernel(
      set.conditions, reference_bones, model->log_mean_, model->log_std_, options.kernel_tau,
      options.kernel_shrink, set.body_cues, options.kernel_alpha);
  set.kernel = kernel;
  model->setConditionAnchors(set.conditions, reference_bones, kernel.tau, kernel.shrink,
                             set.body_cues, kernel.alphas);
  return set;
}

CgaeStepLosses cgaeStepLoss(Cgae& model, const CgaeTrainingSet& set,
                            const CgaeTrainingOptions& options, Rng& rng, at::Generator& noise) {
  std::vector<BoneLengths> bones(options.batch);
  std::vector<int64_t> c_rows(options.batch);
  std::vector<float> tail_flags(options.batch);
  for (int i = 0; i < options.batch; ++i) {
    const int k = rng.below(static_cast<int>(set.species.size()));
    bones[i] = sampleIndividual(*set.species[k], rng, options.scale_sd, options.bone_sd);
    c_rows[i] = k;
    tail_flags[i] = set.species[k]->has_tail ? 1.0f : 0.0f;
  }
  const auto b = bonesTensor(bones);
  const auto c = set.conditions.index_select(0, torch::tensor(c_rows, torch::kInt64));
  const auto has_tail = torch::tensor(tail_flags, torch::kFloat32);
  model->train();
  const CgaeForward out = model->forward(b, c, noise);
  const CgaeLossTerms loss = cgaeLoss(out, b, has_tail, options.beta, options.tail_weight);
  CgaeStepLosses result;
  result.optimised = loss.total;
  if (options.typical_weight > 0) {
    const auto typical = model->decode(torch::zeros_like(out.mu), c);
    const auto err = (typical.log_bones - torch::log(b.clamp_min(1e-6))) * existingBoneMask(b);
    const auto term = err.pow(2).sum(1).mean();
    result.typical = term.item<double>();
    result.optimised = result.optimised + options.typical_weight * term;
  }
  result.loss = loss.total.item<double>();
  result.recon = loss.recon.item<double>();
  result.kl = loss.kl.item<double>();
  return result;
}

CgaeTrainingHistory trainCgae(Cgae& model, const SpeciesTable& table,
                              const CgaeTrainingOptions& options) {
  if (options.steps < 1 || options.batch < 1)
    throw std::invalid_argument("trainCgae: expected steps >= 1 and batch >= 1");
  Rng rng(options.seed);
  const CgaeTrainingSet set = prepareCgaeTraining(model, table, options, rng);
  CgaeTrainingHistory history;
  history.kernel_tau = set.kernel.tau;
  history.kernel_shrink = set.kernel.shrink;
  history.kernel_alphas = set.kernel.alphas;
  history.loo_mae_m = set.kernel.loo_mae_m;
  history.loo_mean_species_mae_m = set.kernel.loo_mean_species_mae_m;
  history.species = set.ids;
  model->train();
  torch::optim::AdamW optimizer(
      model->parameters(),
      torch::optim::AdamWOptions(options.lr).weight_decay(options.weight_decay));
  at::Generator noise = at::detail::createCPUGenerator(options.seed ^ 0x5DEECE66Dull);
  const auto start = std::chrono::steady_clock::now();
  for (int step = 0; step < options.steps; ++step) {
    // Cosine-annealed learning rate: fast early progress, a settled model at the end.
    const double lr =
        options.lr * 0.5 * (1.0 + std::cos(M_PI * step / static_cast<double>(options.steps)));
    for (auto& group : optimizer.param_groups())
      static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
    const CgaeStepLosses loss = cgaeStepLoss(model, set, options, rng, noise);
    optimizer.zero_grad();
    loss.optimised.backward();
    torch::nn::utils::clip_grad_norm_(model->parameters(), options.grad_clip);
    optimizer.step();
    history.loss.push_back(loss.loss);
    history.typical.push_back(loss.typical);
    history.recon.push_back(loss.recon);
    history.kl.push_back(loss.kl);
  }
  history.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  model->eval();
  return history;
}

std::vector<CgaeSpeciesError> evaluateCgae(Cgae& model, const SpeciesTable& table,
                                           const std::vector<std::string>& trained,
                                           const std::vector<std::string>& evaluated) {
  std::vector<const Species*> seen;
  for (const std::string& id : trained) seen.push_back(&table.at(id));
  if (seen.empty()) throw std::invalid_argument("evaluateCgae: expected trained species");
  const BoneLengths mean_all = meanBones(seen);
  model->eval();
  std::vector<CgaeSpeciesError> out;
  for (const std::string& id : evaluated) {
    const Species& s = table.at(id);
    const std::vector<float> c = speciesCondition(s.wordnet_lemma);
    CgaeSpeciesError e;
    e.id = id;
    const BoneLengths predicted = model->sampleBones(c, {}, speciesBodyCues(s.wordnet_lemma));
    e.cgae_mae_m = maeOf(predicted, s.bones);
    e.cgae_rel = relOf(predicted, s.bones);
    e.mean_species_mae_m = maeOf(mean_all, s.bones);
    e.mean_species_rel = relOf(mean_all, s.bones);
    std::vector<const Species*> same_plan;
    for (const Species* t : seen)
      if (t->plan == s.plan) same_plan.push_back(t);
    const BoneLengths plan_mean = same_plan.empty() ? mean_all : meanBones(same_plan);
    e.same_plan_mae_m = maeOf(plan_mean, s.bones);
    e.same_plan_rel = relOf(plan_mean, s.bones);
    double best = -2;
    const Species* nearest = seen.front();
    for (const Species* t : seen) {
      const double sim = conditionSimilarity(c, speciesCondition(t->wordnet_lemma));
      if (sim > best) {
        best = sim;
        nearest = t;
      }
    }
    e.nearest_id = nearest->id;
    e.nearest_mae_m = maeOf(nearest->bones, s.bones);
    e.nearest_rel = relOf(nearest->bones, s.bones);
    out.push_back(e);
  }
  return out;
}

}  // namespace xmogen
