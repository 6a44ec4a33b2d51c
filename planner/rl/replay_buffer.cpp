#include "planner/rl/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "grid/errors.h"

namespace hcpp::planner::rl {

namespace {

std::uint8_t toByte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

void appendBytes(const std::uint8_t* bytes, std::size_t n, std::vector<float>& out) {
  const std::size_t start = out.size();
  out.resize(start + n);
  for (std::size_t i = 0; i < n; ++i) out[start + i] = bytes[i] * (1.0f / 255.0f);
}

template <typename T>
void put(std::vector<std::uint8_t>& out, const T* data, std::size_t count) {
  const std::size_t start = out.size();
  out.resize(start + count * sizeof(T));
  if (count) std::memcpy(out.data() + start, data, count * sizeof(T));
}

template <typename T>
void take(const std::vector<std::uint8_t>& in, std::size_t& at, T* data, std::size_t count) {
  if (at + count * sizeof(T) > in.size()) throw InputError("checkpoint replay buffer is truncated");
  if (count) std::memcpy(data, in.data() + at, count * sizeof(T));
  at += count * sizeof(T);
}

}  // namespace

void StateBatch::clear(int frames_per_state) {
  batch = 0;
  frames = frames_per_state;
  grid.clear();
  global.clear();
  scalars.clear();
}

void takeReadyTransitions(std::deque<PendingStep>& pending, std::int64_t next_frame, int n,
                          double gamma, bool episode_over, bool terminal,
                          std::vector<Transition>& out) {
  while (!pending.empty() && (static_cast<int>(pending.size()) >= n || episode_over)) {
    const int k = std::min<int>(n, static_cast<int>(pending.size()));
    double ret = 0, discount = 1;
    for (int i = 0; i < k; ++i) {
      ret += discount * pending[i].reward;
      discount *= gamma;
    }
    out.push_back({pending.front().frame, next_frame, pending.front().action,
                   static_cast<float>(ret), terminal ? 0.0f : static_cast<float>(discount)});
    pending.pop_front();
  }
}

void quantise(const Observation& obs, std::uint8_t valid_mask, Frame& out) {
  out.grid.resize(obs.grid.size());
  for (std::size_t i = 0; i < obs.grid.size(); ++i) out.grid[i] = toByte(obs.grid[i]);
  out.global.resize(obs.global.size());
  for (std::size_t i = 0; i < obs.global.size(); ++i) out.global[i] = toByte(obs.global[i]);
  out.scalars = obs.scalars;
  out.valid_mask = valid_mask;
}

void appendState(const std::vector<const Frame*>& frames, StateBatch& out) {
  for (const Frame* f : frames) {
    appendBytes(f->grid.data(), f->grid.size(), out.grid);
    appendBytes(f->global.data(), f->global.size(), out.global);
    out.scalars.insert(out.scalars.end(), f->scalars.begin(), f->scalars.end());
  }
  ++out.batch;
}

ReplayBuffer::ReplayBuffer(const ObservationShape& shape, int capacity, int history)
    : grid_size_(shape.channels * shape.height * shape.width),
      global_size_(shape.channels * shape.global_size * shape.global_size),
      scalar_count_(shape.scalars),
      history_(std::max(1, history)),
      capacity_(std::max(1, capacity)) {
  // Each transition adds one frame, each episode one more; with at least one step per episode
  // a ring of twice the transitions (plus the history and n-step reach) never drops a live frame.
  frame_capacity_ = 2 * capacity_ + 2 * history_ + 256;
  grid_.resize(static_cast<std::size_t>(frame_capacity_) * grid_size_);
  global_.resize(static_cast<std::size_t>(frame_capacity_) * global_size_);
  scalars_.resize(static_cast<std::size_t>(frame_capacity_) * scalar_count_);
  masks_.resize(frame_capacity_);
  episode_first_.resize(frame_capacity_);
  transitions_.resize(capacity_);
}

std::int64_t ReplayBuffer::addFrame(const Frame& frame, bool episode_start) {
  const std::int64_t id = next_frame_++;
  const std::size_t s = slot(id);
  std::copy(frame.grid.begin(), frame.grid.end(), grid_.begin() + s * grid_size_);
  std::copy(frame.global.begin(), frame.global.end(), global_.begin() + s * global_size_);
  std::copy(frame.scalars.begin(), frame.scalars.end(), scalars_.begin() + s * scalar_count_);
  masks_[s] = frame.valid_mask;
  episode_first_[s] = episode_start || id == 0 ? id : episode_first_[slot(id - 1)];
  return id;
}

void ReplayBuffer::addTransition(const Transition& t) {
  transitions_[head_] = t;
  head_ = (head_ + 1) % capacity_;
  count_ = std::min(count_ + 1, capacity_);
}

void ReplayBuffer::appendHistory(std::int64_t frame_id, StateBatch& out) const {
  const std::int64_t first = episode_first_[slot(frame_id)];
  for (int k = history_ - 1; k >= 0; --k) {
    const std::size_t s = slot(std::max(first, frame_id - k));
    appendBytes(grid_.data() + s * grid_size_, grid_size_, out.grid);
    appendBytes(global_.data() + s * global_size_, global_size_, out.global);
    out.scalars.insert(out.scalars.end(), scalars_.begin() + s * scalar_count_,
                       scalars_.begin() + (s + 1) * scalar_count_);
  }
  ++out.batch;
}

void ReplayBuffer::sample(int batch_size, std::mt19937_64& rng, Batch& out, bool append) const {
  if (!append) {
    out.state.clear(history_);
    out.next.clear(history_);
    out.actions.clear();
    out.returns.clear();
    out.discounts.clear();
    out.next_masks.clear();
  }
  std::uniform_int_distribution<std::int64_t> pick(0, count_ - 1);
  for (int i = 0; i < batch_size; ++i) {
    const Transition& t = transitions_[pick(rng)];
    appendHistory(t.state, out.state);
    appendHistory(t.next, out.next);
    out.actions.push_back(t.action);
    out.returns.push_back(t.ret);
    out.discounts.push_back(t.discount);
    out.next_masks.push_back(masks_[slot(t.next)]);
  }
}

std::vector<std::uint8_t> ReplayBuffer::serialize() const {
  std::vector<std::uint8_t> out;
  const std::int64_t header[] = {grid_size_, global_size_, scalar_count_, history_,
                                 capacity_, next_frame_, count_, head_};
  put(out, header, 8);
  put(out, grid_.data(), grid_.size());
  put(out, global_.data(), global_.size());
  put(out, scalars_.data(), scalars_.size());
  put(out, masks_.data(), masks_.size());
  put(out, episode_first_.data(), episode_first_.size());
  put(out, transitions_.data(), transitions_.size());
  return out;
}

void ReplayBuffer::deserialize(const std::vector<std::uint8_t>& bytes) {
  std::size_t at = 0;
  std::int64_t header[8];
  take(bytes, at, header, 8);
  if (header[0] != grid_size_ || header[1] != global_size_ || header[2] != scalar_count_ ||
      header[3] != history_ || header[4] != capacity_) {
    throw InputError("checkpoint replay buffer does not match the settings");
  }
  next_frame_ = header[5];
  count_ = header[6];
  head_ = header[7];
  take(bytes, at, grid_.data(), grid_.size());
  take(bytes, at, global_.data(), global_.size());
  take(bytes, at, scalars_.data(), scalars_.size());
  take(bytes, at, masks_.data(), masks_.size());
  take(bytes, at, episode_first_.data(), episode_first_.size());
  take(bytes, at, transitions_.data(), transitions_.size());
}

}  // namespace hcpp::planner::rl
