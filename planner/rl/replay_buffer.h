#pragma once
// Experience replay of plain structs (no torch): observation frames stored once each, quantised
// to bytes (the full-map channels are exactly 0/1; pooled global means lose < 0.2 %), and
// transitions that refer to frames by id, so a T-frame history costs no copies. Tensors are
// built from a sampled Batch only at learning time.
#include <cstdint>
#include <deque>
#include <random>
#include <vector>

#include "planner/observation.h"

namespace hcpp::planner::rl {

// Network input for `batch` states of `frames` frames each, oldest frame first, row-major in the
// order (state, frame, channel, row, col).
struct StateBatch {
  int batch = 0;
  int frames = 0;
  std::vector<float> grid;
  std::vector<float> global;  // empty in full-map mode
  std::vector<float> scalars;
  void clear(int frames_per_state);
};

struct Batch {
  StateBatch state;
  StateBatch next;
  std::vector<std::int64_t> actions;
  std::vector<float> returns;    // n-step discounted reward sum
  std::vector<float> discounts;  // gamma^k, 0 when the episode really ended inside the n steps
  std::vector<std::uint8_t> next_masks;  // bit a set: move a is valid in the next state
  int demonstrations = 0;  // the first this many transitions are demonstrated (margin loss)
};

struct Transition {
  std::int64_t state = 0;  // frame ids
  std::int64_t next = 0;
  std::int32_t action = 0;
  float ret = 0.0f;
  float discount = 0.0f;
};

// A step whose n-step transition is not complete yet: the frame it started from, the move, and
// its (scaled) reward.
struct PendingStep {
  std::int64_t frame = 0;
  int action = 0;
  double reward = 0;
};

// After a step that ended on frame `next_frame`: moves the n-step transitions that are ready
// from the front of `pending` to `out`. A transition is ready once n steps follow its start, or
// at once when the episode is over (`episode_over`), with as many steps as remain. Its return is
// sum_i gamma^i r_i over those k steps and its discount gamma^k, or 0 when the episode really
// ended (`terminal`, not a truncation), so the target does not bootstrap past the end.
void takeReadyTransitions(std::deque<PendingStep>& pending, std::int64_t next_frame, int n,
                          double gamma, bool episode_over, bool terminal,
                          std::vector<Transition>& out);

// One quantised frame, the acting-side twin of a replay frame.
struct Frame {
  std::vector<std::uint8_t> grid;
  std::vector<std::uint8_t> global;
  std::vector<float> scalars;
  std::uint8_t valid_mask = 0xff;
};
void quantise(const Observation& obs, std::uint8_t valid_mask, Frame& out);
// Appends one state of the given frames (oldest first) to `out`.
void appendState(const std::vector<const Frame*>& frames, StateBatch& out);

class ReplayBuffer {
 public:
  ReplayBuffer(const ObservationShape& shape, int capacity, int history);

  // Stores a frame and returns its id; `episode_start` marks the first frame of an episode, which
  // bounds the history (earlier slots repeat the first frame).
  std::int64_t addFrame(const Frame& frame, bool episode_start);
  void addTransition(const Transition& t);
  int size() const { return static_cast<int>(count_); }
  // Uniform sample with replacement; `append` adds to `out` instead of replacing it (a batch
  // drawn from two buffers). Neither touches out.demonstrations.
  void sample(int batch_size, std::mt19937_64& rng, Batch& out, bool append = false) const;

  // Everything as bytes (for checkpoints) and back; throws InputError on a mismatch.
  std::vector<std::uint8_t> serialize() const;
  void deserialize(const std::vector<std::uint8_t>& bytes);

 private:
  void appendHistory(std::int64_t frame_id, StateBatch& out) const;
  std::size_t slot(std::int64_t id) const { return static_cast<std::size_t>(id % frame_capacity_); }

  int grid_size_ = 0;
  int global_size_ = 0;
  int scalar_count_ = 0;
  int history_ = 1;
  std::int64_t capacity_ = 0;
  std::int64_t frame_capacity_ = 0;
  // Frames, ring-indexed by id.
  std::vector<std::uint8_t> grid_;
  std::vector<std::uint8_t> global_;
  std::vector<float> scalars_;
  std::vector<std::uint8_t> masks_;
  std::vector<std::int64_t> episode_first_;
  std::int64_t next_frame_ = 0;
  // Transitions, a ring.
  std::vector<Transition> transitions_;
  std::int64_t count_ = 0;
  std::int64_t head_ = 0;
};

}  // namespace hcpp::planner::rl
