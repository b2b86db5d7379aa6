#include "models/sampler.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/rng.h"
#include "core/skeleton.h"
#include "models/token_schedule.h"

namespace xmogen {
namespace {

// A setting as the user typed it ("3", "1e+10"), not std::to_string's "3.000000".
std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// Restores the module's training flag on scope exit: sampling must not leave a generator that
// is being trained in eval mode.
class EvalModeGuard {
 public:
  explicit EvalModeGuard(torch::nn::Module& module)
      : module_(module), was_training_(module.is_training()) {
    module_.eval();
  }
  ~EvalModeGuard() { module_.train(was_training_); }
  EvalModeGuard(const EvalModeGuard&) = delete;
  EvalModeGuard& operator=(const EvalModeGuard&) = delete;

 private:
  torch::nn::Module& module_;
  bool was_training_;
};

std::string shapeOf(const torch::Tensor& t) {
  if (!t.defined()) return "undefined";
  std::string s = "(";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + ")";
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("Sampler: " + what);
}

void validateRequests(const SampleRequests& r, int64_t latent_dim) {
  const int64_t batch = static_cast<int64_t>(r.tokens.size());
  require(batch >= 1, "tokens: at least one request expected");
  int64_t length = 0;
  for (size_t b = 0; b < r.tokens.size(); ++b) {
    require(r.tokens[b] >= 1,
            "tokens[" + std::to_string(b) + "] must be >= 1, got " + std::to_string(r.tokens[b]));
    length = std::max(length, r.tokens[b]);
  }
  const std::string bs = std::to_string(batch);
  require(r.tpose.defined() && r.tpose.dim() == 3 && r.tpose.size(0) == batch &&
              r.tpose.size(1) == kNumJoints && r.tpose.size(2) == 3 && r.tpose.is_floating_point(),
          "tpose: expected (" + bs + ", 25, 3) float, got " + shapeOf(r.tpose));
  require(r.text.sentence.defined() && r.text.sentence.size(0) == batch && r.text.words.defined() &&
              r.text.words.size(0) == batch && r.text.padding.defined() &&
              r.text.padding.size(0) == batch,
          "text: expected " + bs + " rows, got sentence " + shapeOf(r.text.sentence));
  require(r.known.defined() == r.known_latents.defined(),
          "known and known_latents: give both or neither");
  if (r.known.defined()) {
    const std::string ls = std::to_string(length);
    require(r.known.dim() == 2 && r.known.size(0) == batch && r.known.size(1) == length &&
                r.known.scalar_type() == torch::kBool,
            "known: expected (" + bs + ", " + ls + ") bool, got " + shapeOf(r.known));
    require(r.known_latents.dim() == 3 && r.known_latents.size(0) == batch &&
                r.known_latents.size(1) == length && r.known_latents.size(2) == latent_dim &&
                r.known_latents.is_floating_point(),
            "known_latents: expected (" + bs + ", " + ls + ", " + std::to_string(latent_dim) +
                ") float, got " + shapeOf(r.known_latents));
  }
  require(r.seeds.empty() || static_cast<int64_t>(r.seeds.size()) == batch,
          "seeds: expected 0 or " + bs + " entries, got " + std::to_string(r.seeds.size()));
}

// One request's unknown positions in unmasking order and its (L, d) noise block.
struct RequestPlan {
  std::vector<int> order;
  std::vector<int> remaining;  // maskedAfterIteration(order.size(), R)
};

}  // namespace

OdeSolver parseOdeSolver(const std::string& name) {
  if (name == "euler") return OdeSolver::kEuler;
  if (name == "heun") return OdeSolver::kHeun;
  throw std::invalid_argument("solver: expected \"euler\" or \"heun\", got \"" + name + "\"");
}

const char* odeSolverName(OdeSolver solver) {
  return solver == OdeSolver::kEuler ? "euler" : "heun";
}

GuidanceSchedule parseGuidanceSchedule(const std::string& name) {
  if (name == "constant") return GuidanceSchedule::kConstant;
  if (name == "linear") return GuidanceSchedule::kLinear;
  throw std::invalid_argument("guidance schedule must be constant or linear, got '" + name + "'");
}

const char* guidanceScheduleName(GuidanceSchedule schedule) {
  return schedule == GuidanceSchedule::kConstant ? "constant" : "linear";
}

double scheduledGuidance(double omega, GuidanceSchedule schedule, int64_t known, int64_t length) {
  if (schedule == GuidanceSchedule::kConstant || length <= 0) return omega;
  return 1.0 + (omega - 1.0) * static_cast<double>(known) / static_cast<double>(length);
}

SamplerOptions SamplerOptions::fromConfig(const SampleConfig& config) {
  SamplerOptions options;
  options.iterations = config.iterations;
  options.ode_steps = config.ode_steps;
  options.solver = parseOdeSolver(config.solver);
  options.guidance = config.guidance;
  options.temperature = config.temperature;
  options.guidance_schedule = parseGuidanceSchedule(config.guidance_schedule);
  options.validate();
  return options;
}

void SamplerOptions::validate() const {
  if (iterations < 1) {
    throw std::invalid_argument("sampler: iterations must be >= 1, got " +
                                std::to_string(iterations));
  }
  if (ode_steps < 1) {
    throw std::invalid_argument("sampler: ode_steps must be >= 1, got " +
                                std::to_string(ode_steps));
  }
  if (!(guidance >= 0 && guidance <= kMaxGuidance))
    throw std::invalid_argument("sampler: guidance must be in [0, " + number(kMaxGuidance) +
                                "], got " + number(guidance));
  if (!(temperature >= 0 && temperature <= kMaxTemperature))
    throw std::invalid_argument("sampler: temperature must be in [0, " + number(kMaxTemperature) +
                                "], got " + number(temperature));
}

torch::Tensor integrateFlow(const VelocityField& velocity, const torch::Tensor& z0, int steps,
                            OdeSolver solver) {
  if (steps < 1) throw std::invalid_argument("integrateFlow: steps must be >= 1");
  const double dt = 1.0 / steps;
  torch::Tensor z = z0;
  for (int i = 0; i < steps; ++i) {
    const double tau = i * dt;
    const torch::Tensor v = velocity(z, tau);
    if (solver == OdeSolver::kEuler) {
      z = z + dt * v;
    } else {
      // (i + 1) * dt rather than tau + dt: the last step ends at tau = 1 exactly.
      const torch::Tensor v_next = velocity(z + dt * v, (i + 1) * dt);
      z = z + (0.5 * dt) * (v + v_next);
    }
  }
  return z;
}

torch::Tensor guidedVelocity(XMoGenGeneratorImpl& generator, const torch::Tensor& z, double tau,
                             const torch::Tensor& h_cond, const torch::Tensor& h_uncond,
                             double omega) {
  const int64_t n = z.size(0);
  if (!h_uncond.defined() || omega == 1.0) {
    return generator.velocity(z, torch::full({n}, tau, z.options()), h_cond);
  }
  const torch::Tensor v = generator.velocity(
      torch::cat({z, z}), torch::full({2 * n}, tau, z.options()), torch::cat({h_cond, h_uncond}));
  const torch::Tensor v_c = v.narrow(0, 0, n), v_u = v.narrow(0, n, n);
  return v_u + omega * (v_c - v_u);
}

Sampler::Sampler(XMoGenGenerator generator, SamplerOptions options)
    : generator_(std::move(generator)), options_(options) {
  if (!generator_) throw std::invalid_argument("Sampler: generator is null");
  options_.validate();
}

SampleResult Sampler::sample(const SampleRequests& requests, const SampleCallback& on_iteration,
                             const std::atomic<bool>* cancel) const {
  XMoGenGeneratorImpl& gen = *generator_.ptr();  // sampling changes no weights
  const int64_t d = gen.latentDim();
  validateRequests(requests, d);
  c10::InferenceMode inference;
  EvalModeGuard eval(gen);

  const int64_t batch = static_cast<int64_t>(requests.tokens.size());
  int64_t length = 0;
  for (int64_t l : requests.tokens) length = std::max(length, l);
  const int iterations = options_.iterations;
  const bool guided = options_.guidance != 1.0;
  // Under the constant schedule every token takes options_.guidance; only a schedule needs a
  // weight per chosen token.
  const bool scheduled = guided && options_.guidance_schedule != GuidanceSchedule::kConstant;

  // Validity, known mask and known tokens (normalised) of the padded batch.
  auto valid_acc = torch::zeros({batch, length}, torch::kBool);
  for (int64_t b = 0; b < batch; ++b) valid_acc[b].narrow(0, 0, requests.tokens[b]).fill_(true);
  const torch::Tensor valid = valid_acc;
  torch::Tensor known = requests.known.defined() ? (requests.known.to(torch::kBool) & valid)
                                                 : torch::zeros({batch, length}, torch::kBool);
  torch::Tensor tokens = torch::zeros({batch, length, d});
  if (requests.known.defined()) {
    const torch::Tensor normalised = gen.normalizeLatents(requests.known_latents.to(torch::kFloat));
    tokens = torch::where(known.unsqueeze(-1), normalised, tokens);
  }
  torch::Tensor masked = valid & ~known;

  // Per-request order and noise, from the request's seed alone.
  std::vector<RequestPlan> plans(batch);
  torch::Tensor noise = torch::zeros({batch, length, d});
  auto known_acc = known.accessor<bool, 2>();
  for (int64_t b = 0; b < batch; ++b) {
    const uint64_t seed =
        requests.seeds.empty() ? requestSeed(options_.seed, b) : requests.seeds[b];
    std::vector<int> unknown;
    for (int64_t i = 0; i < requests.tokens[b]; ++i) {
      if (!known_acc[b][i]) unknown.push_back(static_cast<int>(i));
    }
    plans[b].order = unmaskOrder(unknown, Rng::forStream(seed, 0).next());
    plans[b].remaining = maskedAfterIteration(static_cast<int>(unknown.size()), iterations);
    Rng rng = Rng::forStream(seed, 1);
    std::vector<float> block(static_cast<size_t>(requests.tokens[b] * d));
    for (float& x : block) x = static_cast<float>(rng.normal());
    noise[b]
        .narrow(0, 0, requests.tokens[b])
        .copy_(torch::from_blob(block.data(), {requests.tokens[b], d}, torch::kFloat));
  }

  // Text memory once; the hidden() inputs that do not change between iterations.
  const TextMemory memory =
      guided ? TextMemory::concat(gen.encodeText(requests.text), gen.nullText(batch))
             : gen.encodeText(requests.text);
  const torch::Tensor tpose = requests.tpose.to(torch::kFloat);
  const torch::Tensor tpose_in = guided ? torch::cat({tpose, tpose}) : tpose;
  const torch::Tensor valid_in = guided ? torch::cat({valid, valid}) : valid;
  const int64_t rows = guided ? 2 * batch : batch;

  const FlowHeadInference head = gen.headInference();

  SampleResult result;
  for (int r = 1; r <= iterations; ++r) {
    if (cancel != nullptr && cancel->load()) {
      result.cancelled = true;
      break;
    }
    // Flat (b * L + i) indices of the positions chosen this iteration, request by request, and
    // under a schedule the guidance weight of each (its request's, at this iteration).
    std::vector<int64_t> chosen;
    std::vector<float> weights;
    for (int64_t b = 0; b < batch; ++b) {
      const RequestPlan& p = plans[b];
      const int unknown = static_cast<int>(p.order.size());
      for (int k = unknown - p.remaining[r - 1]; k < unknown - p.remaining[r]; ++k) {
        chosen.push_back(b * length + p.order[k]);
      }
      if (scheduled)
        weights.resize(chosen.size(),
                       static_cast<float>(scheduledGuidance(
                           options_.guidance, options_.guidance_schedule,
                           requests.tokens[b] - p.remaining[r], requests.tokens[b])));
    }
    if (!chosen.empty()) {
      const torch::Tensor index = torch::tensor(chosen, torch::kLong);
      const torch::Tensor tokens_in = guided ? torch::cat({tokens, tokens}) : tokens;
      const torch::Tensor masked_in = guided ? torch::cat({masked, masked}) : masked;
      const torch::Tensor h =
          gen.hidden(tokens_in, masked_in, tpose_in, memory, valid_in).reshape({rows * length, -1});
      // Condition rows of the chosen tokens, [cond; uncond], projected once for all N steps.
      const torch::Tensor rows_index = guided ? torch::cat({index, index + batch * length}) : index;
      const torch::Tensor context = head.context(h.index_select(0, rows_index));
      const torch::Tensor z0 =
          noise.reshape({batch * length, d}).index_select(0, index) * options_.temperature;
      const double omega = options_.guidance;
      const int64_t n = index.size(0);
      const torch::Tensor omegas =
          scheduled ? torch::tensor(weights, torch::kFloat).unsqueeze(1) : torch::Tensor();
      const torch::Tensor z1 = integrateFlow(
          [&](const torch::Tensor& z, double tau) {
            if (!guided) return head.velocity(z, tau, context);
            const torch::Tensor v = head.velocity(z, tau, context, 2);
            // v_u + omega * (v_c - v_u)
            if (scheduled) return torch::lerp(v.narrow(0, n, n), v.narrow(0, 0, n), omegas);
            return torch::lerp(v.narrow(0, n, n), v.narrow(0, 0, n), omega);
          },
          z0, options_.ode_steps, options_.solver);
      tokens.view({batch * length, d}).index_copy_(0, index, z1);
      masked.view({batch * length}).index_fill_(0, index, false);
    }
    result.iterations_run = r;
    if (on_iteration) on_iteration(SampleProgress{r, iterations, tokens, masked});
  }

  result.valid = valid;
  result.tokens = tokens;
  torch::Tensor latents = gen.denormalizeLatents(tokens);
  if (requests.known.defined()) {
    latents = torch::where(known.unsqueeze(-1), requests.known_latents.to(torch::kFloat), latents);
  }
  // Padding and (after a cancel) still-unknown positions are zero, not denormalised zeros.
  result.latents = latents * (valid & ~masked).unsqueeze(-1);
  return result;
}

}  // namespace xmogen
