// The only translation unit with torch in planner/rl: the Q-networks (plain CNN heads, dueling,
// MoE-D3QN) and the agent that trains them.
#include "planner/rl/agent.h"

#include <torch/torch.h>

#include <dlfcn.h>

#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <future>
#include <mutex>
#include <sstream>
#include <thread>

#include "grid/errors.h"
#include "grid/process_memory.h"

namespace hcpp::planner::rl {

namespace {

namespace nn = torch::nn;
using torch::Tensor;

// Squeeze-and-excitation channel attention: global average pool -> bottleneck -> sigmoid scale.
struct SqueezeExciteImpl : nn::Module {
  SqueezeExciteImpl(int channels, int reduction) {
    const int bottleneck = std::max(1, channels / reduction);
    down = register_module("down", nn::Linear(channels, bottleneck));
    up = register_module("up", nn::Linear(bottleneck, channels));
  }
  Tensor forward(const Tensor& x) {
    Tensor s = x.mean({2, 3});
    s = torch::sigmoid(up(torch::relu(down(s))));
    return x * s.unsqueeze(-1).unsqueeze(-1);
  }
  nn::Linear down{nullptr}, up{nullptr};
};
TORCH_MODULE(SqueezeExcite);

// Depthwise 3x3 (one filter per channel) then pointwise 1x1: about 1/9 of a full 3x3's cost.
// se_reduction 0: no squeeze-excitation in this block.
struct SeparableBlockImpl : nn::Module {
  SeparableBlockImpl(int in, int out, int stride, int se_reduction) {
    depthwise = register_module(
        "depthwise", nn::Conv2d(nn::Conv2dOptions(in, in, 3).stride(stride).padding(1).groups(in)));
    pointwise = register_module("pointwise", nn::Conv2d(nn::Conv2dOptions(in, out, 1)));
    if (se_reduction > 0) se = register_module("se", SqueezeExcite(out, se_reduction));
  }
  Tensor forward(const Tensor& x) {
    const Tensor y = torch::relu(pointwise(depthwise(x)));
    return se ? se(y) : y;
  }
  nn::Conv2d depthwise{nullptr}, pointwise{nullptr};
  SqueezeExcite se{nullptr};
};
TORCH_MODULE(SeparableBlock);

// Encodes one view (the map or local crop, or the pooled global view) of a frame. The second
// layer has stride 2: it quarters the cost of everything after it.
struct ViewEncoderImpl : nn::Module {
  ViewEncoderImpl(int channels, int size_h, int size_w, int width, bool separable, int se_reduction,
                  bool se_first_block, bool full_first_block) {
    if (separable && full_first_block) {
      // MobileNet's layout: a full convolution first, depthwise-separable blocks after it. A
      // depthwise first layer has one 3x3 filter per input plane, and our planes are one-hot
      // cell classes, so it can only blur each class before mixing them; a full first layer
      // sees class patterns (crop edge next to an uncovered cell, ...). docs/benchmarks.md.
      conv1 =
          register_module("conv1", nn::Conv2d(nn::Conv2dOptions(channels, width, 3).padding(1)));
      block2 = register_module("block2", SeparableBlock(width, width, 2, se_reduction));
    } else if (separable) {
      // Squeeze-excitation on the full-resolution block cost more than both convolutions of the
      // encoder (3.7 ms forward + backward on [256, 32, 12, 12] against 0.7 ms after the stride-2
      // block, measured on the 2-core machine), so by default only the second block has it.
      block1 = register_module(
          "block1", SeparableBlock(channels, width, 1, se_first_block ? se_reduction : 0));
      block2 = register_module("block2", SeparableBlock(width, width, 2, se_reduction));
    } else {
      conv1 =
          register_module("conv1", nn::Conv2d(nn::Conv2dOptions(channels, width, 3).padding(1)));
      conv2 = register_module("conv2",
                              nn::Conv2d(nn::Conv2dOptions(width, width, 3).stride(2).padding(1)));
    }
    flat = width * ((size_h + 1) / 2) * ((size_w + 1) / 2);
  }
  Tensor forward(const Tensor& x) {
    Tensor y;
    if (block1) {
      y = block2(block1(x));
    } else if (block2) {
      y = block2(torch::relu(conv1(x)));
    } else {
      y = torch::relu(conv2(torch::relu(conv1(x))));
    }
    return y.flatten(1);
  }
  SeparableBlock block1{nullptr}, block2{nullptr};
  nn::Conv2d conv1{nullptr}, conv2{nullptr};
  int flat = 0;
};
TORCH_MODULE(ViewEncoder);

// The parameters of one expert of Eq. 11: a feature transform with its own value and advantage
// heads. QNet::expertQValues runs all experts at once.
struct ExpertImpl : nn::Module {
  ExpertImpl(int in, int hidden) {
    transform = register_module("transform", nn::Linear(in, hidden));
    value = register_module("value", nn::Linear(hidden, 1));
    advantage = register_module("advantage", nn::Linear(hidden, kActions));
  }
  nn::Linear transform{nullptr}, value{nullptr}, advantage{nullptr};
};
TORCH_MODULE(Expert);

struct NetOutput {
  Tensor q;     // [N, actions]
  Tensor gate;  // [N, experts], undefined without MoE
};

struct QNetImpl : nn::Module {
  explicit QNetImpl(const AgentSpec& spec) : spec(spec) {
    const ObservationShape& s = spec.shape;
    const NetworkSettings& n = spec.network;
    moe = spec.algorithm == Algorithm::MoeD3qn;
    frame_skip = moe && n.use_lstm && n.frame_skip;
    const int width = moe ? n.frame_channels : n.conv_channels;
    const bool separable = moe && n.separable;
    grid_encoder = register_module(
        "grid_encoder", ViewEncoder(s.channels, s.height, s.width, width, separable,
                                    n.se_reduction, n.se_first_block, n.full_first_block));
    int flat = grid_encoder->flat;
    if (s.global_size > 0) {
      global_encoder = register_module(
          "global_encoder", ViewEncoder(s.channels, s.global_size, s.global_size, width,
                                        separable, n.se_reduction, n.se_first_block,
                                        n.full_first_block));
      flat += global_encoder->flat;
    }
    const int features = moe ? n.frame_features : n.hidden;
    frame_fc = register_module("frame_fc", nn::Linear(flat + s.scalars, features));
    if (!moe) {
      if (usesDueling(spec.algorithm)) {
        value = register_module("value", nn::Linear(features, 1));
        advantage = register_module("advantage", nn::Linear(features, kActions));
      } else {
        q_head = register_module("q_head", nn::Linear(features, kActions));
      }
      return;
    }
    int state_width = features;
    if (n.use_lstm) {
      lstm = register_module(
          "lstm",
          nn::LSTM(nn::LSTMOptions(features, n.lstm_hidden).bidirectional(true).batch_first(true)));
      state_width = 2 * n.lstm_hidden + (frame_skip ? features : 0);
    }
    experts = register_module("experts", nn::ModuleList());
    for (int e = 0; e < n.experts; ++e) experts->push_back(Expert(state_width, n.expert_hidden));
    if (n.shared_expert) {
      shared_expert = register_module("shared_expert", Expert(state_width, n.expert_hidden));
    }
    gate_down = register_module(
        "gate_down", nn::Linear(nn::LinearOptions(state_width, n.gate_rank).bias(false)));
    gate_up = register_module("gate_up", nn::Linear(n.gate_rank, n.experts));
  }

  // grid [N*T, C, H, W], global [N*T, C, G, G] or undefined, scalars [N*T, S]. The CNN runs
  // once over all N*T frames.
  NetOutput forward(const Tensor& grid, const Tensor& global, const Tensor& scalars, int frames,
                    double tau) {
    Tensor f;
    if (frames > 1 && !spec.network.history_gradient && torch::GradMode::is_enabled()) {
      // Only the current frame's encoding takes gradients; the T-1 earlier frames are encoded
      // without, which saves their share of the encoder's backward pass (truncating the
      // gradient through time at the encoder, as truncated BPTT does through an RNN).
      const int64_t states = grid.size(0) / frames;
      const auto current = [&](const Tensor& x) {
        return x.view({states, frames, -1}).select(1, frames - 1);
      };
      const auto earlier = [&](const Tensor& x) {
        return x.view({states, frames, -1}).narrow(1, 0, frames - 1);
      };
      const auto encode = [&](const Tensor& g, const Tensor& gl, const Tensor& sc) {
        std::vector<Tensor> parts = {grid_encoder(g)};
        if (global_encoder) parts.push_back(global_encoder(gl));
        parts.push_back(sc);
        return torch::relu(frame_fc(torch::cat(parts, 1)));
      };
      const auto frameRows = [&](const Tensor& x, bool last) {
        // [N*T, C, H, W] -> the rows of the last frame or of the earlier ones, image-shaped.
        const Tensor v = x.view({states, frames, x.size(1), x.size(2), x.size(3)});
        return last ? v.select(1, frames - 1).contiguous(torch::MemoryFormat::ChannelsLast)
                    : v.narrow(1, 0, frames - 1)
                          .reshape({states * (frames - 1), x.size(1), x.size(2), x.size(3)})
                          .contiguous(torch::MemoryFormat::ChannelsLast);
      };
      Tensor past;
      {
        torch::NoGradGuard no_grad;
        past = encode(frameRows(grid, false), global.defined() ? frameRows(global, false) : global,
                      earlier(scalars).reshape({states * (frames - 1), -1}))
                   .view({states, frames - 1, -1});
      }
      const Tensor now = encode(frameRows(grid, true),
                                global.defined() ? frameRows(global, true) : global,
                                current(scalars).contiguous());
      f = torch::cat({past, now.unsqueeze(1)}, 1).view({states * frames, -1});
    } else {
      std::vector<Tensor> parts = {grid_encoder(grid)};
      if (global_encoder) parts.push_back(global_encoder(global));
      parts.push_back(scalars);
      f = torch::relu(frame_fc(torch::cat(parts, 1)));
    }
    NetOutput out;
    if (!moe) {
      if (q_head) {
        out.q = q_head(f);
      } else {
        const Tensor a = advantage(f);
        out.q = value(f) + a - a.mean(1, true);  // Eq. 9
      }
      return out;
    }
    const int64_t states = f.size(0) / frames;
    f = f.view({states, frames, f.size(1)});
    Tensor h;
    if (lstm) {
      // h_n: [2 directions, N, hidden]; the forward direction's last state has read frames
      // 1..T, the backward one's T..1. Both together are the state (Eq. 10).
      const Tensor h_n = std::get<0>(std::get<1>(lstm->forward(f)));
      h = frame_skip ? torch::cat({h_n[0], h_n[1], f.select(1, frames - 1)}, 1)
                     : torch::cat({h_n[0], h_n[1]}, 1);
    } else {
      h = f.select(1, frames - 1);
    }
    const Tensor q_experts = expertQValues(h);                  // [N, E (+1 shared), A]
    out.gate = torch::softmax(gate_up(gate_down(h)) / tau, 1);  // Eq. 12-13
    const int64_t gated = out.gate.size(1);
    out.q = (out.gate.unsqueeze(-1) * q_experts.narrow(1, 0, gated)).sum(1);  // Eq. 11
    if (shared_expert) out.q = out.q + q_experts.select(1, gated);
    return out;
  }

  // Every expert's Q-values (Eq. 9 per expert) as two batched products instead of three small
  // products per expert: one over the experts' transforms laid side by side and one over their
  // value and advantage heads. The parameters stay per expert (what model files hold); only
  // their views are joined here. The same values as one expert at a time up to float rounding
  // (the summation order differs), in fewer ops.
  // The shared expert, if any, comes last.
  Tensor expertQValues(const Tensor& h) {
    std::vector<Tensor> w1, b1, w2, b2;
    const auto add = [&](const ExpertImpl& e) {
      w1.push_back(e.transform->weight);
      b1.push_back(e.transform->bias);
      w2.push_back(torch::cat({e.value->weight, e.advantage->weight}, 0));  // [1+A, hidden]
      b2.push_back(torch::cat({e.value->bias, e.advantage->bias}, 0));
    };
    for (const auto& module : *experts) add(*module->as<Expert>());
    if (shared_expert) add(*shared_expert);
    const int64_t count = static_cast<int64_t>(w1.size());
    const Tensor t =
        torch::relu(torch::nn::functional::linear(h, torch::cat(w1, 0), torch::cat(b1, 0)))
            .view({h.size(0), count, -1});                                      // [N, E, hidden]
    const Tensor heads = torch::stack(w2, 0);                                   // [E, 1+A, hidden]
    const Tensor out = torch::matmul(t.transpose(0, 1), heads.transpose(1, 2))  // [E, N, 1+A]
                           .transpose(0, 1) +
                       torch::stack(b2, 0);                                     // [N, E, 1+A]
    const Tensor v = out.narrow(2, 0, 1);
    const Tensor a = out.narrow(2, 1, kActions);
    return v + a - a.mean(2, true);
  }

  AgentSpec spec;
  bool moe = false;
  bool frame_skip = false;
  ViewEncoder grid_encoder{nullptr}, global_encoder{nullptr};
  nn::Linear frame_fc{nullptr}, q_head{nullptr}, value{nullptr}, advantage{nullptr};
  nn::LSTM lstm{nullptr};
  nn::ModuleList experts{nullptr};
  Expert shared_expert{nullptr};
  nn::Linear gate_down{nullptr}, gate_up{nullptr};
};
TORCH_MODULE(QNet);

// Bit a of `masks` -> a boolean [N, actions] tensor.
Tensor maskTensor(const std::vector<std::uint8_t>& masks, const torch::Device& device) {
  std::vector<std::uint8_t> bits(masks.size() * kActions);
  for (std::size_t i = 0; i < masks.size(); ++i) {
    for (int a = 0; a < kActions; ++a) bits[i * kActions + a] = (masks[i] >> a) & 1;
  }
  return torch::from_blob(bits.data(), {static_cast<int64_t>(masks.size()), kActions},
                          torch::kUInt8)
      .to(device, torch::kBool, false, true);
}

// Eq. 8 (double) or the max target, over valid next moves when masking.
Tensor computeTargets(const Tensor& q_online_next, const Tensor& q_target_next,
                      const Tensor& returns, const Tensor& discounts, const Tensor& valid,
                      bool double_dqn, bool mask_invalid) {
  const float kNeg = -1e9f;
  Tensor chooser = double_dqn ? q_online_next : q_target_next;
  if (mask_invalid) chooser = chooser.masked_fill(valid.logical_not(), kNeg);
  const Tensor best = chooser.argmax(1, true);
  const Tensor next_value = q_target_next.gather(1, best).squeeze(1);
  return returns + discounts * next_value;
}

Tensor floatTensor(const std::vector<float>& v, std::vector<int64_t> shape,
                   const torch::Device& device) {
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat32)
      .to(device, false, true);
}

Tensor bytesTensor(const std::string& text) {
  return torch::from_blob(const_cast<char*>(text.data()), {static_cast<int64_t>(text.size())},
                          torch::kUInt8)
      .clone();
}

std::string tensorBytes(const Tensor& t) {
  const Tensor c = t.to(torch::kCPU).contiguous();
  return std::string(reinterpret_cast<const char*>(c.data_ptr<std::uint8_t>()), c.numel());
}

torch::Device chooseDevice(const std::string& name) {
  if (name == "cuda") {
    if (!torch::cuda::is_available()) {
      throw InputError("--device cuda: this libtorch has no CUDA support or no GPU was found");
    }
    return torch::Device(torch::kCUDA);
  }
  if (name != "cpu") throw InputError("--device " + name + ": expected cpu or cuda");
  return torch::Device(torch::kCPU);
}

template <typename F>
auto wrapTorch(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    what = what.substr(0, what.find('\n'));
    throw InputError(path + ": cannot read or write this model/checkpoint file (" + what + ")");
  }
}

// One long-lived thread that runs torch jobs beside the caller's (the target network's forward
// during an update). A pool thread of torch's would do, but libtorch 1.13's C++ API exposes only
// at::launch, whose inter-op pool may also run other work; this keeps the job on its own core.
class TorchWorker {
 public:
  TorchWorker() : thread_([this] { loop(); }) {}
  ~TorchWorker() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }
  TorchWorker(const TorchWorker&) = delete;
  TorchWorker& operator=(const TorchWorker&) = delete;

  // One job at a time: the caller waits on the returned future before submitting the next.
  std::future<void> submit(std::function<void()> job) {
    std::packaged_task<void()> task(std::move(job));
    std::future<void> done = task.get_future();
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      job_ = std::move(task);
      has_job_ = true;
    }
    wake_.notify_one();
    return done;
  }

 private:
  void loop() {
    // OpenMP's thread count is per thread: give this one the count torch was set to.
    at::init_num_threads();
    for (;;) {
      std::packaged_task<void()> task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return stop_ || has_job_; });
        if (stop_) return;
        task = std::move(job_);
        has_job_ = false;
      }
      task();  // an exception lands in the future
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::packaged_task<void()> job_;
  bool has_job_ = false;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace

struct Agent::Impl {
  explicit Impl(const AgentSpec& spec)
      : device(chooseDevice(spec.device)), online(spec), target(spec) {
    online->to(device);
    target->to(device);
    target->eval();
    flattenOnline();
    optimizer = std::make_unique<torch::optim::Adam>(
        std::vector<Tensor>{flat_weights}, torch::optim::AdamOptions(spec.training.learning_rate));
  }

  // The online network's parameters become views of one flat tensor and their gradients views
  // of another, so zeroing, clipping and Adam are a handful of ops on one tensor instead of
  // several per parameter tensor (the MoE-D3QN network has 60 of them, and libtorch 1.13 has no
  // multi-tensor Adam). Loading weights replaces parameter storage, so every load calls this
  // again; the flat tensors themselves (which Adam holds) stay the same objects.
  void flattenOnline() {
    torch::NoGradGuard no_grad;
    std::vector<Tensor> params = online->parameters();
    int64_t total = 0;
    for (const Tensor& p : params) total += p.numel();
    if (!flat_weights.defined()) {
      const auto options = torch::TensorOptions().dtype(torch::kFloat32).device(device);
      flat_weights = torch::empty({total}, options);
      flat_weights.mutable_grad() = torch::zeros({total}, options);
    }
    const Tensor flat_grads = flat_weights.grad();
    int64_t at = 0;
    for (Tensor& p : params) {
      const int64_t n = p.numel();
      Tensor weights = flat_weights.narrow(0, at, n).view(p.sizes());
      weights.copy_(p);
      p.set_data(weights);
      p.mutable_grad() = flat_grads.narrow(0, at, n).view(p.sizes());
      at += n;
    }
  }

  TorchWorker& worker() {
    if (!worker_thread) worker_thread = std::make_unique<TorchWorker>();
    return *worker_thread;
  }

  NetOutput run(QNet& net, const StateBatch& s, double tau) {
    const ObservationShape& sh = net->spec.shape;
    const int64_t n = static_cast<int64_t>(s.batch) * s.frames;
    const std::size_t per_view = static_cast<std::size_t>(n) * sh.channels;
    if (s.grid.size() != per_view * sh.height * sh.width ||
        s.global.size() != per_view * sh.global_size * sh.global_size ||
        s.scalars.size() != static_cast<std::size_t>(n) * sh.scalars) {
      throw PlanningError("internal error: a state batch does not match the network's " +
                          sh.describe() + " observation");
    }
    // Channels-last frames: oneDNN's convolutions forward + backward on the MoE-D3QN encoder
    // measured 20-25 % faster on the 2-core machine than with channels-first.
    const auto channels_last = torch::MemoryFormat::ChannelsLast;
    const Tensor grid = floatTensor(s.grid, {n, sh.channels, sh.height, sh.width}, device)
                            .contiguous(channels_last);
    Tensor global;
    if (sh.global_size > 0) {
      global = floatTensor(s.global, {n, sh.channels, sh.global_size, sh.global_size}, device)
                   .contiguous(channels_last);
    }
    const Tensor scalars = floatTensor(s.scalars, {n, sh.scalars}, device);
    return net->forward(grid, global, scalars, s.frames, tau);
  }

  torch::Device device;
  QNet online;
  QNet target;
  Tensor flat_weights;  // every online parameter is a view of this; its grad holds theirs
  std::unique_ptr<torch::optim::Adam> optimizer;
  std::unique_ptr<TorchWorker> worker_thread;  // made at the first parallel update
};

Agent::Agent(const AgentSpec& spec, std::uint64_t seed) : spec_(spec) {
  grid::keepFreedMemoryInHeap();
  torch::manual_seed(seed);
  impl_ = std::make_unique<Impl>(spec_);
  copyToTarget();
}

Agent::~Agent() = default;

std::vector<float> Agent::qValues(const StateBatch& states, double tau) const {
  torch::NoGradGuard no_grad;
  const Tensor q = impl_->run(impl_->online, states, tau).q.to(torch::kCPU).contiguous();
  return std::vector<float>(q.data_ptr<float>(), q.data_ptr<float>() + q.numel());
}

int Agent::greedyAction(const StateBatch& state, std::uint8_t valid_mask, double tau) const {
  const std::vector<float> q = qValues(state, tau);
  int best = -1;
  for (int a = 0; a < kActions; ++a) {
    if (valid_mask != 0 && !((valid_mask >> a) & 1)) continue;
    if (best < 0 || q[a] > q[best]) best = a;
  }
  return best < 0 ? 0 : best;
}

std::vector<float> Agent::gateWeights(const StateBatch& states, double tau) const {
  torch::NoGradGuard no_grad;
  const NetOutput out = impl_->run(impl_->online, states, tau);
  if (!out.gate.defined()) return {};
  const Tensor g = out.gate.to(torch::kCPU).contiguous();
  return std::vector<float>(g.data_ptr<float>(), g.data_ptr<float>() + g.numel());
}

LearnStats Agent::learn(const Batch& batch, double tau, bool diagnostics) {
  Impl& m = *impl_;
  const TrainingSettings& t = spec_.training;
  const int64_t n = batch.state.batch;
  const Tensor actions =
      torch::from_blob(const_cast<int64_t*>(batch.actions.data()), {n, 1}, torch::kInt64)
          .to(m.device, false, true);
  const Tensor returns = floatTensor(batch.returns, {n}, m.device);
  const Tensor discounts = floatTensor(batch.discounts, {n}, m.device);

  // The target network's forward depends on nothing this update changes, so it can run on the
  // worker while this thread runs the online network; the results are the same either way.
  Tensor q_target_next;
  const auto target_forward = [&] {
    torch::NoGradGuard no_grad;
    q_target_next = m.run(m.target, batch.next, tau).q;
  };
  std::future<void> target_done;
  if (t.parallel_target) {
    target_done = m.worker().submit(target_forward);
  } else {
    target_forward();
  }
  const bool double_dqn = usesDoubleTarget(spec_.algorithm);
  Tensor q_online_next;
  NetOutput out;
  try {
    if (double_dqn) {
      torch::NoGradGuard no_grad;
      q_online_next = m.run(m.online, batch.next, tau).q;
    }
    out = m.run(m.online, batch.state, tau);
  } catch (...) {
    // The worker's job refers to this frame's tensors: let it finish before they go.
    if (target_done.valid()) target_done.wait();
    throw;
  }
  if (target_done.valid()) target_done.get();  // rethrows the worker's exception
  Tensor target_values;
  {
    torch::NoGradGuard no_grad;
    target_values = computeTargets(double_dqn ? q_online_next : q_target_next, q_target_next,
                                   returns, discounts, maskTensor(batch.next_masks, m.device),
                                   double_dqn, t.mask_invalid);
  }
  const Tensor q_taken = out.q.gather(1, actions).squeeze(1);
  Tensor loss = torch::nn::functional::huber_loss(
      q_taken, target_values, torch::nn::functional::HuberLossFuncOptions().delta(t.huber_delta));
  LearnStats stats;
  stats.loss = loss.item<double>();
  const int64_t demonstrated = std::min<int64_t>(batch.demonstrations, n);
  if (demonstrated > 0 && t.demo_weight > 0) {
    // DQfD's large-margin loss on the demonstrated transitions: zero once the demonstrated
    // move's Q exceeds every other move's by the margin.
    const Tensor q_demo = out.q.narrow(0, 0, demonstrated);
    const Tensor taken = actions.narrow(0, 0, demonstrated);
    const Tensor margins = torch::full_like(q_demo, t.demo_margin).scatter(1, taken, 0.0);
    const Tensor margin_loss =
        (std::get<0>((q_demo + margins).max(1)) - q_demo.gather(1, taken).squeeze(1)).mean();
    stats.margin_loss = margin_loss.item<double>();
    loss = loss + t.demo_weight * margin_loss;
  }
  if (out.gate.defined()) {
    // Load balancing: E * sum_e (mean usage_e)^2 - 1, 0 when the batch uses experts evenly.
    const Tensor usage = out.gate.mean(0);
    const Tensor balance = usage.pow(2).sum() * static_cast<double>(usage.size(0)) - 1.0;
    stats.balance_loss = balance.item<double>();
    stats.expert_entropy = -(usage * torch::log(usage + 1e-12)).sum().item<double>();
    if (t.load_balance > 0) loss = loss + t.load_balance * balance;
    if (diagnostics) {
      torch::NoGradGuard no_grad;
      stats.gate_entropy =
          -(out.gate * torch::log(out.gate + 1e-12)).sum(1).mean().item<double>();
      const Tensor u = usage.to(torch::kCPU).to(torch::kFloat64).contiguous();
      stats.usage.assign(u.data_ptr<double>(), u.data_ptr<double>() + u.numel());
    }
  }
  if (diagnostics) {
    torch::NoGradGuard no_grad;
    stats.q_mean = q_taken.mean().item<double>();
    stats.q_abs_max = out.q.abs().max().item<double>();
    stats.target_mean = target_values.mean().item<double>();
    stats.td_abs = (target_values - q_taken).abs().mean().item<double>();
  }
  m.flat_weights.grad().zero_();
  loss.backward();
  if (t.grad_clip > 0) {
    stats.grad_norm = torch::nn::utils::clip_grad_norm_(m.flat_weights, t.grad_clip);
  } else if (diagnostics) {
    stats.grad_norm = m.flat_weights.grad().norm().item<double>();
  }
  m.optimizer->step();

  if (t.polyak > 0) {
    torch::NoGradGuard no_grad;
    const auto src = m.online->parameters();
    auto dst = m.target->parameters();
    for (std::size_t i = 0; i < src.size(); ++i) dst[i].lerp_(src[i], t.polyak);
  }
  return stats;
}

void Agent::copyToTarget() {
  torch::NoGradGuard no_grad;
  const auto src = impl_->online->parameters();
  auto dst = impl_->target->parameters();
  for (std::size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
}

std::vector<std::pair<std::string, double>> Agent::gradientNorms() const {
  std::vector<std::pair<std::string, double>> groups;
  for (const auto& item : impl_->online->named_parameters()) {
    // Group by the first name component, and by expert index for "experts.<e>.".
    std::string name = item.key();
    std::string group = name.substr(0, name.find('.'));
    if (group == "experts") {
      const std::size_t second = name.find('.', 8);
      group = name.substr(0, second);
    }
    const Tensor g = item.value().grad();
    const double sq = g.defined() ? g.pow(2).sum().item<double>() : 0.0;
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const auto& entry) { return entry.first == group; });
    if (it == groups.end()) {
      groups.emplace_back(group, sq);
    } else {
      it->second += sq;
    }
  }
  for (auto& entry : groups) entry.second = std::sqrt(entry.second);
  return groups;
}

namespace {

// FNV-1a over the bytes of a network's parameters and buffers, in their order. libtorch's zip
// reader does not check its records' CRCs, so a model file stores this and a load compares it:
// weights damaged on a card or in a copy are refused, not flown. (Written by hand: torch has no
// digest of a module, and the project's other hashes are over files, not tensors.)
std::string weightsDigest(torch::nn::Module& net) {
  std::uint64_t hash = 1469598103934665603ULL;
  const auto add = [&hash](const Tensor& t) {
    const Tensor c = t.detach().to(torch::kCPU).contiguous();
    const auto* bytes = static_cast<const unsigned char*>(c.data_ptr());
    for (std::size_t i = 0, n = c.numel() * c.element_size(); i < n; ++i) {
      hash = (hash ^ bytes[i]) * 1099511628211ULL;
    }
  };
  for (const Tensor& p : net.parameters()) add(p);
  for (const Tensor& b : net.buffers()) add(b);
  std::ostringstream out;
  out << std::hex << hash;
  return out.str();
}

constexpr const char* kWeightsDigestKey = "online_fnv1a";

}  // namespace

void Agent::saveModel(const std::string& path, const std::string& meta) const {
  wrapTorch(path, [&] {
    torch::serialize::OutputArchive archive;
    torch::serialize::OutputArchive online;
    impl_->online->save(online);
    archive.write("online", online);
    archive.write("meta", bytesTensor(meta));
    archive.write(kWeightsDigestKey, bytesTensor(weightsDigest(*impl_->online)));
    archive.save_to(path);
  });
}

void Agent::saveCheckpoint(const std::string& path, const std::string& meta,
                           const Blobs& blobs) const {
  wrapTorch(path, [&] {
    torch::serialize::OutputArchive archive;
    torch::serialize::OutputArchive online, target, optimizer;
    impl_->online->save(online);
    impl_->target->save(target);
    impl_->optimizer->save(optimizer);
    archive.write("online", online);
    archive.write("target", target);
    archive.write("optimizer", optimizer);
    archive.write("meta", bytesTensor(meta));
    std::string names;
    for (const auto& [name, bytes] : blobs) {
      names += name + "\n";
      archive.write("blob_" + name,
                    torch::from_blob(const_cast<std::uint8_t*>(bytes.data()),
                                     {static_cast<int64_t>(bytes.size())}, torch::kUInt8));
    }
    archive.write("blob_names", bytesTensor(names));
    archive.save_to(path);
  });
}

void Agent::loadCheckpoint(const std::string& path, Blobs& blobs) {
  wrapTorch(path, [&] {
    torch::serialize::InputArchive archive;
    archive.load_from(path, impl_->device);
    torch::serialize::InputArchive online, target, optimizer;
    archive.read("online", online);
    archive.read("target", target);
    archive.read("optimizer", optimizer);
    impl_->online->load(online);
    impl_->flattenOnline();
    impl_->target->load(target);
    impl_->optimizer->load(optimizer);
    Tensor names_tensor;
    archive.read("blob_names", names_tensor);
    const std::string names = tensorBytes(names_tensor);
    blobs.clear();
    std::size_t at = 0;
    while (at < names.size()) {
      const std::size_t end = names.find('\n', at);
      const std::string name = names.substr(at, end - at);
      at = end + 1;
      Tensor t;
      archive.read("blob_" + name, t);
      const std::string bytes = tensorBytes(t);
      blobs.emplace_back(name, std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
    }
  });
}

void Agent::loadModelWeights(const std::string& path) {
  wrapTorch(path, [&] {
    torch::serialize::InputArchive archive;
    archive.load_from(path, impl_->device);
    torch::serialize::InputArchive online;
    archive.read("online", online);
    impl_->online->load(online);
    // Files from before the digest have none, and load as they did.
    Tensor digest;
    if (archive.try_read(kWeightsDigestKey, digest) &&
        tensorBytes(digest) != weightsDigest(*impl_->online)) {
      throw InputError(path +
                       ": the model's weights are damaged (their checksum does not "
                       "match); copy the file again or re-train it");
    }
    impl_->flattenOnline();
  });
  copyToTarget();
}

std::string Agent::exportWeights() const {
  torch::serialize::OutputArchive archive;
  impl_->online->save(archive);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void Agent::importWeights(const std::string& bytes) {
  torch::serialize::InputArchive archive;
  std::istringstream in(bytes);
  archive.load_from(in, impl_->device);
  impl_->online->load(archive);
  impl_->flattenOnline();
}

std::string Agent::readMeta(const std::string& path) {
  return wrapTorch(path, [&] {
    torch::serialize::InputArchive archive;
    archive.load_from(path, torch::Device(torch::kCPU));
    Tensor meta;
    archive.read("meta", meta);
    return tensorBytes(meta);
  });
}

void setTorchThreads(int threads) {
  if (threads <= 0) return;
  torch::set_num_threads(threads);
  // torch does not pass its thread count on to OpenBLAS, whose pthread build then runs larger
  // products on every core and leaves its threads spinning between calls: measured on the 2-core
  // machine, a MoE-D3QN training run spent 11 of its 21 s wall in system time on the second
  // core, which the parallel target forward wants. Looked up at run time because the BLAS
  // behind libblas.so.3 may not be OpenBLAS.
  using SetThreads = void (*)(int);
  if (auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    set(threads);
  }
}

std::vector<float> duelingAggregate(float value, const std::vector<float>& advantages) {
  const Tensor a = torch::tensor(advantages).unsqueeze(0);
  const Tensor v = torch::full({1, 1}, value);
  const Tensor q = (v + a - a.mean(1, true)).squeeze(0).contiguous();
  return std::vector<float>(q.data_ptr<float>(), q.data_ptr<float>() + q.numel());
}

std::vector<float> tdTargets(const std::vector<float>& q_online_next,
                             const std::vector<float>& q_target_next,
                             const std::vector<float>& returns, const std::vector<float>& discounts,
                             const std::vector<std::uint8_t>& next_masks, bool double_dqn,
                             bool mask_invalid) {
  const torch::Device cpu(torch::kCPU);
  const int64_t n = static_cast<int64_t>(returns.size());
  const Tensor y = computeTargets(floatTensor(q_online_next, {n, kActions}, cpu),
                                  floatTensor(q_target_next, {n, kActions}, cpu),
                                  floatTensor(returns, {n}, cpu), floatTensor(discounts, {n}, cpu),
                                  maskTensor(next_masks, cpu), double_dqn, mask_invalid)
                       .contiguous();
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + n);
}

}  // namespace hcpp::planner::rl
