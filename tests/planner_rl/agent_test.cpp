// The DRL building blocks: schedules (Eq. 2, Eq. 13), targets (Eq. 8), dueling (Eq. 9), the gate
// (Eq. 12-13), gradients through the MoE network, and model files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iterator>
#include <map>
#include <numeric>
#include <random>

#include "../planner/paper_settings.h"
#include "grid/errors.h"
#include "planner/rl/compressed_bytes.h"
#include "planner/rl/model_file.h"
#include "planner/rl/replay_buffer.h"
#include "planner/rl/rollout.h"
#include "random_walk_replay.h"
#include "rl_test_support.h"

namespace hcpp::planner::rl {
namespace {

using testing::smallSettings;
using testing::tinyMap;

const testing::OneThread kOneThread;

TEST(Schedules, EpsilonFollowsEquation2) {
  TrainingSettings t;
  t.eps_max = 1.0;
  t.eps_min = 0.05;
  t.eps_decay = 60;
  t.eps_unit = 0;  // n counts episodes
  EXPECT_DOUBLE_EQ(epsilonAt(t, 0), 1.0);
  EXPECT_NEAR(epsilonAt(t, 60), 0.05 + 0.95 * std::exp(-1.0), 1e-12);
  EXPECT_NEAR(epsilonAt(t, 120), 0.05 + 0.95 * std::exp(-2.0), 1e-12);
  EXPECT_NEAR(epsilonAt(t, 100000), 0.05, 1e-12);
  EXPECT_GT(epsilonAt(t, 10), epsilonAt(t, 11));
}

TEST(Schedules, EpsilonCanCountStepsInBlocks) {
  TrainingSettings t;
  t.eps_max = 1.0;
  t.eps_min = 0.05;
  t.eps_decay = 3;
  t.eps_unit = 1000;  // Eq. 2 with n = step / 1000; the episode count is ignored
  EXPECT_DOUBLE_EQ(epsilonAt(t, 7, 0), 1.0);
  EXPECT_NEAR(epsilonAt(t, 0, 3000), 0.05 + 0.95 * std::exp(-1.0), 1e-12);
  EXPECT_NEAR(epsilonAt(t, 99, 1500), 0.05 + 0.95 * std::exp(-0.5), 1e-12);
  EXPECT_NEAR(epsilonAt(t, 0, 10000000), 0.05, 1e-12);
  EXPECT_GT(epsilonAt(t, 0, 10), epsilonAt(t, 0, 11));
}

TEST(Schedules, TauAnnealsLinearlyToItsFloor) {
  TrainingSettings t;
  t.tau_start = 2.0;
  t.tau_min = 0.5;
  t.tau_anneal_steps = 1000;
  EXPECT_DOUBLE_EQ(tauAt(t, 0), 2.0);
  EXPECT_DOUBLE_EQ(tauAt(t, 500), 1.25);
  EXPECT_DOUBLE_EQ(tauAt(t, 1000), 0.5);
  EXPECT_DOUBLE_EQ(tauAt(t, 5000), 0.5);  // never below tau_min
  t.tau_anneal_steps = 0;                 // default: 80 % of training.steps
  t.steps = 10000;
  EXPECT_DOUBLE_EQ(tauAt(t, 4000), 1.25);
  EXPECT_DOUBLE_EQ(tauAt(t, 9000), 0.5);
}

TEST(Targets, DoubleDqnMatchesHandComputation) {
  // Two next states; the online net prefers action 1 in the first, action 6 in the second.
  std::vector<float> online(16, 0.0f), target(16, 0.0f);
  online[1] = 5;
  target[1] = 2;
  target[3] = 9;  // the target net's own max, which double DQN must not use
  online[8 + 6] = 1;
  target[8 + 6] = -4;
  target[8 + 0] = 3;
  const std::vector<float> returns = {1.0f, 0.5f};
  const std::vector<float> discounts = {0.9f, 0.0f};
  const std::vector<std::uint8_t> masks = {0xff, 0xff};
  const auto y_double = tdTargets(online, target, returns, discounts, masks, true, true);
  EXPECT_NEAR(y_double[0], 1.0 + 0.9 * 2.0, 1e-6);  // Q_target(s', argmax Q_online) = 2
  EXPECT_NEAR(y_double[1], 0.5, 1e-6);              // terminal: no bootstrap
  const auto y_max = tdTargets(online, target, returns, discounts, masks, false, true);
  EXPECT_NEAR(y_max[0], 1.0 + 0.9 * 9.0, 1e-6);
  // Masking action 1 away: the online net's next best is action 0 (0 > -inf), valued 0.
  const std::vector<std::uint8_t> no_one = {0xfd, 0xff};
  const auto y_masked = tdTargets(online, target, returns, discounts, no_one, true, true);
  EXPECT_NEAR(y_masked[0], 1.0, 1e-6);
}

// n-step returns by hand: rewards 1, 2, 4 and gamma 0.5 give 1 + 0.5 * 2 + 0.25 * 4 = 3 with
// discount 0.125 once three steps follow the first; at the episode's end the rest are flushed
// with fewer steps, and a real end (not a truncation) stops the bootstrap.
TEST(Targets, NStepReturnsMatchHandComputation) {
  for (bool terminal : {true, false}) {
    std::deque<PendingStep> pending;
    std::vector<Transition> out;
    pending.push_back({10, 1, 1.0});
    takeReadyTransitions(pending, 11, 3, 0.5, false, false, out);
    pending.push_back({11, 2, 2.0});
    takeReadyTransitions(pending, 12, 3, 0.5, false, false, out);
    EXPECT_TRUE(out.empty());
    pending.push_back({12, 3, 4.0});
    takeReadyTransitions(pending, 13, 3, 0.5, false, false, out);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].state, 10);
    EXPECT_EQ(out[0].next, 13);
    EXPECT_EQ(out[0].action, 1);
    EXPECT_FLOAT_EQ(out[0].ret, 3.0f);
    EXPECT_FLOAT_EQ(out[0].discount, 0.125f);
    // The episode ends on frame 13 with the two steps from frames 11 and 12 still open.
    out.clear();
    takeReadyTransitions(pending, 13, 3, 0.5, true, terminal, out);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_TRUE(pending.empty());
    EXPECT_EQ(out[0].state, 11);
    EXPECT_FLOAT_EQ(out[0].ret, 2.0f + 0.5f * 4.0f);
    EXPECT_FLOAT_EQ(out[0].discount, terminal ? 0.0f : 0.25f);
    EXPECT_EQ(out[1].state, 12);
    EXPECT_EQ(out[1].next, 13);
    EXPECT_FLOAT_EQ(out[1].ret, 4.0f);
    EXPECT_FLOAT_EQ(out[1].discount, terminal ? 0.0f : 0.5f);
  }
}

TEST(Dueling, MeanAdvantageIsRemoved) {
  const std::vector<float> a = {1, 2, 3, 4, 5, 6, 7, 8};
  const std::vector<float> q = duelingAggregate(10.0f, a);
  ASSERT_EQ(q.size(), 8u);
  EXPECT_NEAR(std::accumulate(q.begin(), q.end(), 0.0) / 8.0, 10.0, 1e-5);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(q[i], 10.0 + a[i] - 4.5, 1e-5);
}

struct Fixture {
  grid::TaskMap map = tinyMap();
  PlannerSettings planner = paperSettings();
  ObservationSettings observation;
  Environment env{map, planner, 0};
  ObservationBuilder builder{map, observation};

  AgentSpec spec(Algorithm algorithm) const {
    AgentSpec s;
    s.algorithm = algorithm;
    s.network = smallSettings().network;
    s.training = smallSettings().training;
    s.shape = builder.shape();
    return s;
  }
  // A few states along a random walk, T frames each.
  StateBatch states(int frames, int count, std::uint64_t seed) {
    env.reset(0);
    std::mt19937_64 rng(seed);
    FrameHistory history(frames);
    Observation obs;
    Frame frame;
    builder.build(env, obs);
    quantise(obs, validMoveMask(env), frame);
    history.reset(frame);
    StateBatch all;
    all.clear(frames);
    for (int i = 0; i < count; ++i) {
      StateBatch one;
      history.toState(one);
      all.grid.insert(all.grid.end(), one.grid.begin(), one.grid.end());
      all.global.insert(all.global.end(), one.global.begin(), one.global.end());
      all.scalars.insert(all.scalars.end(), one.scalars.begin(), one.scalars.end());
      ++all.batch;
      grid::Move m;
      do {
        m = static_cast<grid::Move>(rng() % 8);
      } while (!env.isValidMove(m));
      env.step(m);
      if (env.done()) env.reset(0);
      builder.build(env, obs);
      quantise(obs, validMoveMask(env), frame);
      history.push(frame);
    }
    return all;
  }
  ReplayBuffer randomWalkReplay(int frames, int steps, std::uint64_t seed) {
    return testing::randomWalkReplay(env, builder, frames, steps, seed);
  }
};

double entropy(const float* w, int n) {
  double h = 0;
  for (int i = 0; i < n; ++i) h -= w[i] * std::log(w[i] + 1e-12);
  return h;
}

TEST(Gate, WeightsSumToOneAndSharpenAsTauFalls) {
  Fixture f;
  const Agent agent(f.spec(Algorithm::MoeD3qn), 3);
  const StateBatch states = f.states(3, 6, 1);
  const int experts = agent.spec().network.experts;
  const std::vector<float> warm = agent.gateWeights(states, 2.0);
  const std::vector<float> cold = agent.gateWeights(states, 0.1);
  ASSERT_EQ(warm.size(), std::size_t(6 * experts));
  for (int s = 0; s < 6; ++s) {
    EXPECT_NEAR(std::accumulate(&warm[s * experts], &warm[(s + 1) * experts], 0.0), 1.0, 1e-5);
    EXPECT_NEAR(std::accumulate(&cold[s * experts], &cold[(s + 1) * experts], 0.0), 1.0, 1e-5);
    EXPECT_LT(entropy(&cold[s * experts], experts), entropy(&warm[s * experts], experts));
  }
  EXPECT_TRUE(Agent(f.spec(Algorithm::D3qn), 3).gateWeights(f.states(1, 2, 1), 1.0).empty());
}

TEST(Gradients, ReachEveryExpertTheGateAndTheLstm) {
  Fixture f;
  Agent agent(f.spec(Algorithm::MoeD3qn), 4);
  ReplayBuffer replay = f.randomWalkReplay(3, 100, 2);
  std::mt19937_64 rng(2);
  Batch batch;
  replay.sample(32, rng, batch);
  agent.learn(batch, 1.0);
  std::vector<std::string> seen;
  for (const auto& [group, norm] : agent.gradientNorms()) {
    seen.push_back(group);
    EXPECT_GT(norm, 0.0) << group;
  }
  for (const char* group : {"grid_encoder", "frame_fc", "lstm", "experts.0", "experts.1",
                            "experts.2", "gate_down", "gate_up"}) {
    EXPECT_NE(std::find(seen.begin(), seen.end(), group), seen.end()) << group;
  }
}

// The shared expert (network.shared_expert) learns beside the gated ones, which still learn,
// and the gate still mixes only the gated experts.
TEST(Gradients, ReachTheSharedExpertAndEveryGatedOne) {
  Fixture f;
  AgentSpec spec = f.spec(Algorithm::MoeD3qn);
  spec.network.shared_expert = true;
  Agent agent(spec, 4);
  const std::vector<float> gate = agent.gateWeights(f.states(3, 2, 1), 1.0);
  EXPECT_EQ(gate.size(), std::size_t(2 * spec.network.experts));
  ReplayBuffer replay = f.randomWalkReplay(3, 100, 2);
  std::mt19937_64 rng(2);
  Batch batch;
  replay.sample(32, rng, batch);
  agent.learn(batch, 1.0);
  std::map<std::string, double> norms;
  for (const auto& [group, norm] : agent.gradientNorms()) norms[group] = norm;
  ASSERT_TRUE(norms.count("shared_expert"));
  EXPECT_GT(norms["shared_expert"], 0.0);
  for (int e = 0; e < spec.network.experts; ++e) {
    EXPECT_GT(norms["experts." + std::to_string(e)], 0.0) << e;
  }
}

// The target forward on the worker thread, and weights re-imported (which re-points the
// parameters at the optimiser's flat tensor), must not change what learning does.
TEST(Updates, ParallelTargetAndReimportedWeightsLearnTheSame) {
  Fixture f;
  for (Algorithm algorithm : {Algorithm::D3qn, Algorithm::MoeD3qn}) {
    AgentSpec parallel = f.spec(algorithm);
    parallel.training.parallel_target = true;
    AgentSpec serial = parallel;
    serial.training.parallel_target = false;
    Agent a(parallel, 5);
    Agent b(serial, 5);
    b.importWeights(b.exportWeights());
    ReplayBuffer replay = f.randomWalkReplay(parallel.frames(), 80, 3);
    const StateBatch probe = f.states(parallel.frames(), 4, 9);
    const std::vector<float> before = a.qValues(probe, 1.0);
    std::mt19937_64 rng_a(4), rng_b(4);
    Batch batch;
    for (int i = 0; i < 3; ++i) {
      replay.sample(16, rng_a, batch);
      const LearnStats sa = a.learn(batch, 1.0);
      replay.sample(16, rng_b, batch);
      const LearnStats sb = b.learn(batch, 1.0);
      EXPECT_EQ(sa.loss, sb.loss) << algorithmName(algorithm) << " update " << i;
    }
    const std::vector<float> after = a.qValues(probe, 1.0);
    EXPECT_NE(before, after) << algorithmName(algorithm) << ": learning changed nothing";
    EXPECT_EQ(after, b.qValues(probe, 1.0)) << algorithmName(algorithm);
  }
}

TEST(ModelFile, SaveThenLoadGivesIdenticalQValues) {
  Fixture f;
  for (Algorithm algorithm : {Algorithm::Dqn, Algorithm::MoeD3qn}) {
    const AgentSpec spec = f.spec(algorithm);
    const Agent agent(spec, 7);
    const std::string path = testing::tempPath("model.pt");
    agent.saveModel(path, modelMeta(spec, f.observation).dump());
    const LoadedModel loaded = loadModel(path);
    EXPECT_EQ(loaded.spec.algorithm, algorithm);
    EXPECT_TRUE(loaded.spec.shape == spec.shape);
    const StateBatch states = f.states(spec.frames(), 5, 3);
    EXPECT_EQ(agent.qValues(states, 0.7), loaded.agent->qValues(states, 0.7));
    std::remove(path.c_str());
  }
}

// A model file whose weights were damaged (a byte flipped in the largest record of its zip,
// which libtorch's reader does not check) is refused by its checksum, not planned with.
TEST(ModelFile, DamagedWeightsAreRefused) {
  Fixture f;
  const AgentSpec spec = f.spec(Algorithm::MoeD3qn);
  const Agent agent(spec, 7);
  const std::string path = testing::tempPath("damaged.pt");
  agent.saveModel(path, modelMeta(spec, f.observation).dump());
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // The central directory ("PK\1\2" records: the stored size at +20, the local header's offset
  // at +42) says where each record is; its local header ("PK\3\4": the name length at +26, the
  // extra field's at +28) is followed by the name, the extra field and the data.
  const auto u16 = [&](std::size_t at) {
    return static_cast<std::size_t>(static_cast<unsigned char>(bytes[at])) |
           static_cast<std::size_t>(static_cast<unsigned char>(bytes[at + 1])) << 8;
  };
  const auto u32 = [&](std::size_t at) { return u16(at) | u16(at + 2) << 16; };
  std::size_t largest_data = 0, largest_size = 0;
  for (std::size_t at = bytes.find("PK\1\2"); at != std::string::npos && at + 46 < bytes.size();
       at = bytes.find("PK\1\2", at + 4)) {
    const std::size_t size = u32(at + 20), local = u32(at + 42);
    if (local + 30 >= bytes.size()) continue;
    const std::size_t data = local + 30 + u16(local + 26) + u16(local + 28);
    if (size > largest_size && data + size <= bytes.size())
      largest_size = size, largest_data = data;
  }
  ASSERT_GT(largest_size, 1000u);
  EXPECT_NO_THROW(loadModel(path));
  bytes[largest_data + largest_size / 2] ^= 0x5a;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  try {
    loadModel(path);
    ADD_FAILURE() << "a damaged model loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("weights are damaged"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(ModelFile, NotAModelIsAnInputError) {
  const std::string path = testing::tempPath("not_a_model.pt");
  FILE* file = std::fopen(path.c_str(), "w");
  std::fputs("hello", file);
  std::fclose(file);
  EXPECT_THROW(loadModel(path), InputError);
  EXPECT_THROW(loadModel(testing::tempPath("missing.pt")), InputError);
  std::remove(path.c_str());
}

TEST(ReplayBuffer, HistoryStopsAtTheEpisodeStartAndSurvivesSerialisation) {
  Fixture f;
  ReplayBuffer replay(f.builder.shape(), 10, 3);
  Frame frame;
  Observation obs;
  f.builder.build(f.env, obs);
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 4; ++i) {
    obs.scalars[0] = float(i);
    quantise(obs, 0xff, frame);
    ids.push_back(replay.addFrame(frame, i == 0 || i == 2));
  }
  replay.addTransition({ids[2], ids[3], 1, 1.0f, 0.5f});
  std::mt19937_64 rng(0);
  Batch batch;
  replay.sample(1, rng, batch);
  const int s = f.builder.shape().scalars;
  // Frames of the state at id 2: its episode starts there, so all three slots are frame 2.
  EXPECT_EQ(batch.state.scalars[0], 2.0f);
  EXPECT_EQ(batch.state.scalars[s], 2.0f);
  EXPECT_EQ(batch.state.scalars[2 * s], 2.0f);
  EXPECT_EQ(batch.next.scalars[2 * s], 3.0f);
  EXPECT_EQ(batch.next.scalars[0], 2.0f);
  ReplayBuffer copy(f.builder.shape(), 10, 3);
  copy.deserialize(replay.serialize());
  Batch again;
  std::mt19937_64 rng2(0);
  copy.sample(1, rng2, again);
  EXPECT_EQ(again.state.scalars, batch.state.scalars);
  EXPECT_EQ(again.returns, batch.returns);
}

// The replay goes into checkpoints deflated: mostly-zero frames shrink to a few percent, come
// back byte for byte, and damaged data is an input error, not a replay of garbage.
TEST(CompressedBytes, RoundTripShrinksZerosAndRefusesDamage) {
  std::vector<std::uint8_t> bytes(1 << 20, 0);
  for (std::size_t i = 0; i < bytes.size(); i += 97) bytes[i] = static_cast<std::uint8_t>(i % 251);
  const std::vector<std::uint8_t> packed = compressBytes(bytes);
  EXPECT_LT(packed.size(), bytes.size() / 10);
  EXPECT_EQ(decompressBytes(packed, "test"), bytes);
  EXPECT_TRUE(decompressBytes(compressBytes({}), "test").empty());
  std::vector<std::uint8_t> damaged = packed;
  damaged[damaged.size() / 2] ^= 0xff;
  EXPECT_THROW(decompressBytes(damaged, "test"), InputError);
  damaged = packed;
  damaged.resize(packed.size() / 2);
  EXPECT_THROW(decompressBytes(damaged, "test"), InputError);
  EXPECT_THROW(decompressBytes({1, 2, 3}, "test"), InputError);
}

}  // namespace
}  // namespace hcpp::planner::rl
