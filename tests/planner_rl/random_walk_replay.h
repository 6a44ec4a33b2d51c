#pragma once
// A replay buffer filled by a seeded random walk (valid moves only), for the agent tests and the
// RL benchmark. Header-only and free of gtest so the benchmark can include it too.
#include <cstdint>
#include <random>

#include "planner/environment.h"
#include "planner/observation.h"
#include "planner/rl/replay_buffer.h"
#include "planner/rl/rollout.h"

namespace hcpp::planner::rl::testing {

inline ReplayBuffer randomWalkReplay(Environment& env, const ObservationBuilder& builder,
                                     int frames, int steps, std::uint64_t seed) {
  ReplayBuffer replay(builder.shape(), steps + 10, frames);
  std::mt19937_64 rng(seed);
  Observation obs;
  Frame frame;
  env.reset(0);
  builder.build(env, obs);
  quantise(obs, validMoveMask(env), frame);
  std::int64_t id = replay.addFrame(frame, true);
  for (int i = 0; i < steps; ++i) {
    grid::Move m;
    do {
      m = static_cast<grid::Move>(rng() % 8);
    } while (!env.isValidMove(m));
    const StepResult r = env.step(m);
    builder.build(env, obs);
    quantise(obs, validMoveMask(env), frame);
    const std::int64_t next = replay.addFrame(frame, false);
    replay.addTransition({id, next, grid::moveIndex(m), float(r.reward), r.done ? 0.0f : 0.9f});
    id = next;
    if (r.done) {
      env.reset(0);
      builder.build(env, obs);
      quantise(obs, validMoveMask(env), frame);
      id = replay.addFrame(frame, true);
    }
  }
  return replay;
}

}  // namespace hcpp::planner::rl::testing
