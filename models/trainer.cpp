#include "models/trainer.h"

#include <ATen/CPUGeneratorImpl.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "models/distributed.h"

namespace xmogen {

namespace fs = std::filesystem;

double LrSchedule::at(int step) const {
  if (warmup_steps > 0 && step < warmup_steps) return peak * double(step + 1) / warmup_steps;
  const int decay_steps = std::max(1, total_steps - warmup_steps);
  const double progress = std::min(1.0, double(step - warmup_steps) / decay_steps);
  const double cosine = 0.5 * (1.0 + std::cos(M_PI * progress));
  return peak * (min_fraction + (1.0 - min_fraction) * cosine);
}

int defaultTrainThreads() {
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 2 ? int(cores) - 1 : 1;
}

std::string formatRunningLosses(const TrainProgress& progress) {
  std::string out;
  char buf[64];
  for (const auto& [name, value] : progress.running_losses) {
    std::snprintf(buf, sizeof buf, "%.4g", value);
    out += (out.empty() ? "" : "  ") + name + " " + buf;
  }
  return out;
}

Ema::Ema(const torch::nn::Module& module, double decay) : decay_(decay) {
  for (const auto& p : module.named_parameters(true)) {
    shadow_[p.key()] = p.value().detach().clone();
    parameter_names_.push_back(p.key());
  }
  for (const auto& b : module.named_buffers(true)) shadow_[b.key()] = b.value().detach().clone();
}

void Ema::update(const torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  const double d = std::min(decay_, double(1 + updates_) / double(10 + updates_));
  for (const auto& p : module.named_parameters(true))
    shadow_.at(p.key()).mul_(d).add_(p.value().detach(), 1.0 - d);
  for (const auto& b : module.named_buffers(true)) shadow_.at(b.key()).copy_(b.value());
  ++updates_;
}

void Ema::load(const TensorMap& tensors, int64_t updates, const std::string& where) {
  for (auto& [name, t] : shadow_) {
    const auto it = tensors.find(name);
    if (it == tensors.end())
      throw std::runtime_error(where + ": EMA tensor '" + name + "' is missing");
    if (it->second.sizes() != t.sizes())
      throw std::runtime_error(where + ": EMA tensor '" + name + "' has shape " +
                               shapeString(it->second.sizes()) + ", the model expects " +
                               shapeString(t.sizes()));
  }
  for (auto& [name, t] : shadow_) t.copy_(tensors.at(name));
  updates_ = updates;
}

void Ema::copyTo(torch::nn::Module& module) const {
  loadModuleTensors(module, shadow_, "EMA weights");
}

TrainLoopOptions TrainLoopOptions::fromConfig(const TrainConfig& train, int total_steps,
                                              fs::path run_dir, bool resume) {
  TrainLoopOptions o;
  o.total_steps = total_steps;
  o.lr = {train.lr, train.warmup_steps, total_steps, 0.0};
  o.weight_decay = train.weight_decay;
  o.grad_clip = train.grad_clip;
  o.ema_decay = train.ema_decay;
  o.log_every = train.log_every;
  o.checkpoint_every = train.checkpoint_every;
  o.run_dir = std::move(run_dir);
  o.resume = resume;
  return o;
}

TrainLoop::TrainLoop(TrainLoopOptions options) : options_(std::move(options)) {
  if (options_.total_steps <= 0)
    throw std::invalid_argument("training: total_steps must be positive");
  if (options_.run_dir.empty()) throw std::invalid_argument("training: run_dir is empty");
  // The default CPU generator is part of every checkpoint (dropout, noise, masks draw from it).
  addState(
      "torch_default",
      [] {
        at::Generator g = at::detail::getDefaultCPUGenerator();
        std::lock_guard<std::mutex> lock(g.mutex());
        return g.get_state();
      },
      [](const torch::Tensor& t) {
        at::Generator g = at::detail::getDefaultCPUGenerator();
        std::lock_guard<std::mutex> lock(g.mutex());
        g.set_state(t);
      });
}

TrainLoop::~TrainLoop() = default;

void TrainLoop::addModule(const std::string& name, std::shared_ptr<torch::nn::Module> module) {
  if (name.empty() || name.find('/') != std::string::npos)
    throw std::invalid_argument("training: module name '" + name + "' must be non-empty, no '/'");
  for (const auto& [n, m] : modules_)
    if (n == name) throw std::invalid_argument("training: module '" + name + "' added twice");
  if (optimizer_) throw std::logic_error("training: addModule after the optimizer was built");
  modules_.push_back({name, module});
  if (options_.ema_decay > 0) emas_[name] = std::make_unique<Ema>(*module, options_.ema_decay);
}

void TrainLoop::addGenerator(const std::string& name, at::Generator generator) {
  addState(
      "generator_" + name,
      [generator]() mutable {
        std::lock_guard<std::mutex> lock(generator.mutex());
        return generator.get_state();
      },
      [generator](const torch::Tensor& t) mutable {
        std::lock_guard<std::mutex> lock(generator.mutex());
        generator.set_state(t);
      });
}

void TrainLoop::addState(const std::string& name, std::function<torch::Tensor()> save,
                         std::function<void(const torch::Tensor&)> load) {
  for (const NamedState& s : states_)
    if (s.name == name) throw std::invalid_argument("training: state '" + name + "' added twice");
  states_.push_back({name, std::move(save), std::move(load)});
}

const Ema* TrainLoop::ema(const std::string& module) const {
  const auto it = emas_.find(module);
  return it == emas_.end() ? nullptr : it->second.get();
}

torch::optim::AdamW& TrainLoop::optimizer() {
  buildOptimizer();
  return *optimizer_;
}

std::vector<torch::Tensor> TrainLoop::parameters() const {
  std::vector<torch::Tensor> out;
  for (const auto& [name, m] : modules_)
    for (const torch::Tensor& p : m->parameters(true))
      if (p.requires_grad()) out.push_back(p);
  return out;
}

void TrainLoop::buildOptimizer() {
  if (optimizer_) return;
  torch::optim::AdamWOptions o(options_.lr.at(0));
  o.weight_decay(options_.weight_decay).betas({options_.beta1, options_.beta2});
  optimizer_ = std::make_unique<torch::optim::AdamW>(parameters(), o);
}

fs::path TrainLoop::checkpointPath() const {
  const int rank = options_.distributed ? options_.distributed->rank() : 0;
  return options_.run_dir / (rank == 0 ? std::string("checkpoint.safetensors")
                                       : "checkpoint.rank" + std::to_string(rank) + ".safetensors");
}

namespace {

// Running losses for the progress bar (exponential) and window means for the JSONL log.
struct LossTracker {
  explicit LossTracker(int window) : alpha(2.0 / (std::max(1, window) + 1.0)) {}
  void add(const std::map<std::string, double>& losses) {
    for (const auto& [k, v] : losses) {
      auto it = running.find(k);
      if (it == running.end())
        running[k] = v;
      else
        it->second += alpha * (v - it->second);
      window_sum[k] += v;
      window_count[k] += 1;
    }
  }
  std::map<std::string, double> windowMeans() {
    std::map<std::string, double> out;
    for (const auto& [k, s] : window_sum) out[k] = s / window_count[k];
    window_sum.clear();
    window_count.clear();
    return out;
  }
  double alpha;
  std::map<std::string, double> running, window_sum;
  std::map<std::string, int> window_count;
};

}  // namespace

void TrainLoop::run(const StepFunction& step_fn) {
  fs::create_directories(options_.run_dir);
  // A process killed inside writeFileAtomically leaves its temporary file behind; the
  // checkpoint itself is whole (old or new), so the leftovers are only clutter.
  for (const auto& entry : fs::directory_iterator(options_.run_dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(checkpointPath().filename().string() + ".tmp.", 0) == 0) {
      std::error_code ec;
      fs::remove(entry.path(), ec);
    }
  }
  buildOptimizer();
  DistributedContext* dist = options_.distributed;
  const bool rank0 = !dist || dist->rank() == 0;
  double elapsed_before = 0;
  start_step_ = 0;
  if (options_.resume) {
    start_step_ = loadCheckpoint(&elapsed_before);
    // Every rank must go on from the same step: a rank whose checkpoint is older (killed between
    // the ranks' saves) or left by another run would take another number of steps, and the
    // ranks' all-reduces would stop meeting.
    if (dist && !dist->allAgree(start_step_))
      throw std::runtime_error(checkpointPath().string() + ": this rank's checkpoint is at step " +
                               std::to_string(start_step_) +
                               ", another rank's is not: the ranks' checkpoints are not of one "
                               "run (start again without --resume)");
    if (rank0) trimLog(start_step_);
  } else {
    // Every rank starts from rank 0's weights, whatever each process's seed made of them.
    if (dist) dist->broadcastParameters(parameters());
    if (rank0) writeFileAtomically(logPath(), "");
  }

  const std::vector<torch::Tensor> params = parameters();
  LossTracker tracker(options_.log_every);
  using Clock = std::chrono::steady_clock;
  const auto run_start = Clock::now();
  auto window_start = run_start;
  int window_steps = 0;
  auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };

  for (int s = start_step_; s < options_.total_steps; ++s) {
    const double lr = options_.lr.at(s);
    for (auto& group : optimizer_->param_groups())
      static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
    optimizer_->zero_grad();
    std::map<std::string, double> losses = step_fn(s);
    if (dist) dist->allReduceGradients(params);
    if (options_.grad_clip > 0)
      losses["grad_norm"] = torch::nn::utils::clip_grad_norm_(params, options_.grad_clip);
    optimizer_->step();
    for (const auto& [name, m] : modules_) {
      const auto e = emas_.find(name);
      if (e != emas_.end()) e->second->update(*m);
    }
    tracker.add(losses);
    ++window_steps;

    const int done = s + 1;
    const bool log = done % std::max(1, options_.log_every) == 0 || done == options_.total_steps;
    const auto now = Clock::now();
    TrainProgress p;
    p.step = done;
    p.total_steps = options_.total_steps;
    p.lr = lr;
    p.elapsed_s = elapsed_before + seconds(now - run_start);
    const double window_s = seconds(now - window_start);
    p.steps_per_s = window_s > 0 ? window_steps / window_s : 0;
    p.eta_s = p.steps_per_s > 0 ? (options_.total_steps - done) / p.steps_per_s : 0;
    p.running_losses = tracker.running;
    p.logged = log;
    if (log) {
      if (rank0) {
        nlohmann::json line{
            {"step", done}, {"lr", lr}, {"steps_per_s", p.steps_per_s}, {"elapsed_s", p.elapsed_s}};
        for (const auto& [k, v] : tracker.windowMeans()) line[k] = v;
        std::ofstream out(logPath(), std::ios::app);
        out << line.dump() << "\n";
        if (!out) throw std::runtime_error(logPath().string() + ": cannot append the log line");
      }
      window_start = now;
      window_steps = 0;
    }
    if (progress_) progress_(p);
    const bool checkpoint =
        (options_.checkpoint_every > 0 && done % options_.checkpoint_every == 0) ||
        done == options_.total_steps;
    if (checkpoint) saveCheckpoint(done, p.elapsed_s);
  }
}

// Keeps the log lines of steps the checkpoint covers: a run killed after logging step 70 but
// checkpointing at 60 resumes at 60, and lines 61-70 will be written again.
void TrainLoop::trimLog(int completed_steps) {
  std::ifstream in(logPath());
  std::string kept, line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      if (nlohmann::json::parse(line).at("step").get<int>() > completed_steps) continue;
    } catch (const std::exception&) {
      continue;  // a line cut short by the kill
    }
    kept += line + "\n";
  }
  writeFileAtomically(logPath(), kept);
}

}  // namespace xmogen
