// The classical planners: the paper's A* and GA baselines and our TSP planner. Each only decides
// the order of target cells; RouteExecutor flies that order in the environment.
#include <algorithm>
#include <numeric>
#include <random>
#include <tuple>

#include "grid/errors.h"
#include "planner/planner.h"
#include "planner/recharge_schedule.h"
#include "planner/route_executor.h"
#include "planner/swath_planner.h"
#include "planner/visit_order.h"

namespace hcpp::planner {

namespace {

using grid::Cell;

std::vector<Cell> reachableCellsOfLevel(const Environment& env, int level) {
  std::vector<Cell> cells;
  const grid::TaskMap& map = env.map();
  for (int i = 0; i < map.cellCount(); ++i) {
    const Cell c = map.cellOf(i);
    if (map.level(c) == level && env.isReachable(c)) cells.push_back(c);
  }
  return cells;
}

// The paper's A* baseline: fly the A* path to the nearest (Euclidean) uncovered cell of the
// current level, again and again.
class AStarPlanner : public Planner {
 public:
  PlanResult plan(const PlanningProblem& problem, const StopCondition& stop) override {
    RouteExecutor executor(problem, stop);
    Environment& env = executor.env();
    executor.run([&]() -> std::optional<Cell> {
      const int level = env.currentLevel();
      if (level == 0) return std::nullopt;
      const Cell here = env.position();
      std::optional<Cell> best;
      long best_d2 = 0;
      for (Cell c : reachableCellsOfLevel(env, level)) {
        if (env.isCovered(c)) continue;
        const long dr = c.row - here.row, dc = c.col - here.col;
        const long d2 = dr * dr + dc * dc;
        if (!best || d2 < best_d2) {
          best = c;
          best_d2 = d2;
        }
      }
      return best;
    });
    return executor.result("astar");
  }
};

// Flies per-level visiting orders; skips cells covered on the way.
void flyOrders(RouteExecutor& executor, const std::vector<std::vector<Cell>>& orders) {
  for (const std::vector<Cell>& order : orders) {
    for (Cell c : order) {
      if (executor.finished()) return;
      if (executor.env().isCovered(c)) continue;
      executor.flyTo(c);
    }
  }
}

// Our strongest classical planner. Per level in priority order, an open tour over that level's
// cells (nearest neighbour, then 2-opt and Or-opt on geodesic distances). Two ways to fit the
// station trips in are flown and the shorter complete route kept: (1) the tours chained level
// after level with the trips placed by planRechargeStops (shortest path for that order); (2) the
// environment's auto recharge, re-touring the rest of the level from the station after each trip.
class TspPlanner : public Planner {
 public:
  PlanResult plan(const PlanningProblem& problem, const StopCondition& stop) override {
    // One allowance of exact distances for both ways of flying the plan.
    ExactDistanceBudget exact(problem.settings.tsp.exact_distance_limit);
    PlanResult scheduled = planScheduled(problem, exact, stop);
    if (problem.settings.env.recharge != "auto" || problem.map->stations().empty() ||
        problem.map->taskCellCount() > problem.settings.tsp.retour_limit) {
      return scheduled;
    }
    PlanResult retoured = planRetoured(problem, exact, stop);
    auto rank = [](const PlanResult& r) {
      return std::make_tuple(static_cast<int>(r.status), r.route.metrics.path_length,
                             r.route.metrics.energy_used);
    };
    PlanResult& best = rank(retoured) < rank(scheduled) ? retoured : scheduled;
    best.route.planning_seconds = scheduled.route.planning_seconds + retoured.route.planning_seconds;
    return std::move(best);
  }

 private:
  std::vector<Cell> levelTour(const Environment& env, int level, Cell entry,
                              ExactDistanceBudget& exact, const TspSettings& tsp,
                              const StopCondition& stop) {
    std::vector<Cell> cells{entry};
    for (Cell c : reachableCellsOfLevel(env, level)) {
      if (!env.isCovered(c)) cells.push_back(c);
    }
    if (cells.size() == 1) return {};
    const CellDistances distances(env.map(), cells, exact.spend(env.map(), cells.size()));
    std::vector<int> order = nearestNeighbourPath(distances, 0, [&] { return stop.shouldStop(); });
    improveOpenPath(order, distances, tsp.neighbours, tsp.improvement_rounds,
                    [&] { return stop.shouldStop(); });
    std::vector<Cell> tour;
    for (std::size_t i = 1; i < order.size(); ++i) tour.push_back(cells[order[i]]);
    return tour;
  }

  // Whatever a plan missed (a trip forced by noise, say) is finished nearest first.
  void finish(RouteExecutor& executor) {
    Environment& env = executor.env();
    while (!executor.finished() && env.currentLevel() > 0) {
      std::optional<Cell> next;
      for (Cell c : reachableCellsOfLevel(env, env.currentLevel())) {
        if (!env.isCovered(c)) {
          next = c;
          break;
        }
      }
      if (!next || !executor.flyTo(*next)) break;
    }
  }

  PlanResult planScheduled(const PlanningProblem& problem, ExactDistanceBudget& exact,
                           const StopCondition& stop) {
    RouteExecutor executor(problem, stop);
    Environment& env = executor.env();
    std::vector<Cell> sequence;
    Cell entry = env.position();
    for (int level = 1; level <= env.map().levels(); ++level) {
      const std::vector<Cell> tour =
          levelTour(env, level, entry, exact, problem.settings.tsp, stop);
      sequence.insert(sequence.end(), tour.begin(), tour.end());
      if (!sequence.empty()) entry = sequence.back();
    }
    const std::vector<bool> stops = problem.settings.env.recharge == "auto"
                                        ? planRechargeStops(env, executor.paths(), sequence,
                                                            [&] { return stop.shouldStop(); })
                                        : std::vector<bool>(sequence.size(), false);
    for (std::size_t k = 0; k < sequence.size() && !executor.finished(); ++k) {
      if (!env.isCovered(sequence[k])) executor.flyTo(sequence[k]);
      if (stops[k] && !executor.finished()) env.returnToStation();
    }
    finish(executor);
    return executor.result("tsp");
  }

  PlanResult planRetoured(const PlanningProblem& problem, ExactDistanceBudget& exact,
                          const StopCondition& stop) {
    RouteExecutor executor(problem, stop);
    Environment& env = executor.env();
    while (!executor.finished() && env.currentLevel() > 0) {
      const int level = env.currentLevel();
      const int recharges = env.recharges();
      for (Cell c : levelTour(env, level, env.position(), exact, problem.settings.tsp, stop)) {
        if (executor.finished() || env.recharges() != recharges) break;  // re-tour from here
        if (!env.isCovered(c)) executor.flyTo(c);
      }
      if (env.currentLevel() == level && env.recharges() == recharges) break;  // stuck
    }
    finish(executor);
    return executor.result("tsp");
  }
};

// The paper's GA baseline. A chromosome is one visiting order per level (so the priority order
// holds by construction); fitness is the geodesic length of the whole open path from the start.
class GaPlanner : public Planner {
 public:
  PlanResult plan(const PlanningProblem& problem, const StopCondition& stop) override {
    RouteExecutor executor(problem, stop);
    Environment& env = executor.env();
    const GaSettings& ga = problem.settings.ga;
    const grid::TaskMap& map = *problem.map;

    // Node 0 is the start; then the reachable task cells level by level.
    std::vector<Cell> cells{map.start()};
    std::vector<std::pair<int, int>> level_ranges;  // [begin, end) into a chromosome
    for (int level = 1; level <= map.levels(); ++level) {
      const std::vector<Cell> level_cells = reachableCellsOfLevel(env, level);
      const int begin = static_cast<int>(cells.size()) - 1;
      cells.insert(cells.end(), level_cells.begin(), level_cells.end());
      level_ranges.emplace_back(begin, static_cast<int>(cells.size()) - 1);
    }
    const CellDistances distances(
        map, cells,
        exactDistancesAffordable(map, cells.size(), problem.settings.tsp.exact_distance_limit));
    const int genes = static_cast<int>(cells.size()) - 1;
    using Chromosome = std::vector<int>;  // genes are node indices 1..genes
    auto fitness = [&](const Chromosome& c) {
      double length = genes > 0 ? distances(0, c[0]) : 0.0;
      for (int i = 1; i < genes; ++i) length += distances(c[i - 1], c[i]);
      return length;
    };

    std::mt19937_64 rng(problem.seed);
    auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };

    std::vector<Chromosome> population;
    Chromosome identity(genes);
    std::iota(identity.begin(), identity.end(), 1);
    for (int p = 0; p < ga.population; ++p) {
      Chromosome c = identity;
      for (auto [b, e] : level_ranges) std::shuffle(c.begin() + b, c.begin() + e, rng);
      population.push_back(std::move(c));
    }
    std::vector<double> scores(population.size());
    auto evaluate = [&] {
      for (std::size_t i = 0; i < population.size(); ++i) scores[i] = fitness(population[i]);
    };
    auto tournament = [&]() -> const Chromosome& {
      int best = uniform(0, ga.population - 1);
      for (int t = 1; t < ga.tournament; ++t) {
        const int other = uniform(0, ga.population - 1);
        if (scores[other] < scores[best]) best = other;
      }
      return population[best];
    };
    // Order crossover (OX) applied to each level's segment independently.
    auto crossover = [&](const Chromosome& a, const Chromosome& b) {
      Chromosome child = a;
      for (auto [begin, end] : level_ranges) {
        const int n = end - begin;
        if (n < 2) continue;
        int lo = uniform(0, n - 1), hi = uniform(0, n - 1);
        if (lo > hi) std::swap(lo, hi);
        std::vector<char> taken(genes + 1, 0);
        for (int i = lo; i <= hi; ++i) taken[a[begin + i]] = 1;
        int write = (hi + 1) % n;
        for (int k = 0; k < n; ++k) {
          const int gene = b[begin + (hi + 1 + k) % n];
          if (taken[gene]) continue;
          child[begin + write] = gene;
          write = (write + 1) % n;
        }
      }
      return child;
    };
    auto mutate = [&](Chromosome& c) {
      const auto [begin, end] = level_ranges[uniform(0, static_cast<int>(level_ranges.size()) - 1)];
      if (end - begin < 2) return;
      int i = uniform(begin, end - 1), j = uniform(begin, end - 1);
      if (i > j) std::swap(i, j);
      if (chance(0.5)) {
        std::swap(c[i], c[j]);
      } else {
        std::reverse(c.begin() + i, c.begin() + j + 1);
      }
    };

    evaluate();
    for (int generation = 0; generation < ga.generations && !stop.shouldStop(); ++generation) {
      std::vector<int> ranking(population.size());
      std::iota(ranking.begin(), ranking.end(), 0);
      std::stable_sort(ranking.begin(), ranking.end(),
                       [&](int x, int y) { return scores[x] < scores[y]; });
      std::vector<Chromosome> next;
      for (int e = 0; e < std::min(ga.elites, ga.population); ++e) next.push_back(population[ranking[e]]);
      while (static_cast<int>(next.size()) < ga.population) {
        Chromosome child = chance(ga.crossover_rate) ? crossover(tournament(), tournament())
                                                     : tournament();
        if (chance(ga.mutation_rate)) mutate(child);
        next.push_back(std::move(child));
      }
      population = std::move(next);
      evaluate();
    }
    const int best = static_cast<int>(std::min_element(scores.begin(), scores.end()) - scores.begin());
    std::vector<std::vector<Cell>> orders;
    for (auto [begin, end] : level_ranges) {
      std::vector<Cell> order;
      for (int i = begin; i < end; ++i) order.push_back(cells[population[best][i]]);
      orders.push_back(std::move(order));
    }
    flyOrders(executor, orders);
    return executor.result("ga");
  }
};

}  // namespace

namespace {

struct RegisteredPlanner {
  std::string name;
  PlannerFactory factory;
  bool learned = false;
};

std::vector<RegisteredPlanner>& registry() {
  static std::vector<RegisteredPlanner> planners = {
      {"astar", [](const PlannerOptions&) { return std::make_unique<AStarPlanner>(); }},
      {"ga", [](const PlannerOptions&) { return std::make_unique<GaPlanner>(); }},
      {"tsp", [](const PlannerOptions&) { return std::make_unique<TspPlanner>(); }},
      {"swath", [](const PlannerOptions&) { return makeSwathPlanner(); }},
  };
  return planners;
}

const RegisteredPlanner* findPlanner(const std::string& name) {
  for (const RegisteredPlanner& entry : registry()) {
    if (entry.name == name) return &entry;
  }
  return nullptr;
}

}  // namespace

PlanSearch parseSearch(const std::string& text) {
  PlanSearch search;
  if (text == "greedy") return search;
  // The number after `prefix` when it is one from 1 to `most`; 0 otherwise.
  const auto count = [&](const std::string& prefix, int most) {
    if (text.rfind(prefix, 0) != 0) return 0;
    const std::string digits = text.substr(prefix.size());
    if (digits.empty() || digits.size() > 4 ||
        digits.find_first_not_of("0123456789") != std::string::npos) {
      return 0;
    }
    const int n = std::stoi(digits);
    return n >= 1 && n <= most ? n : 0;
  };
  search.beam_width = count("beam:", 1024);
  search.rollout_candidates = count("rollout:", grid::kMoveCount);
  if (!search.any()) {
    throw InputError("--search " + text +
                     ": expected greedy, beam:W with W from 1 to 1024, or rollout:K with K from 1 "
                     "to 8");
  }
  return search;
}

void registerPlanner(const std::string& name, PlannerFactory factory, bool learned) {
  for (RegisteredPlanner& entry : registry()) {
    if (entry.name == name) {
      entry.factory = std::move(factory);
      entry.learned = learned;
      return;
    }
  }
  registry().push_back({name, std::move(factory), learned});
}

std::vector<std::string> plannerNames() {
  std::vector<std::string> names;
  for (const RegisteredPlanner& entry : registry()) names.push_back(entry.name);
  return names;
}

bool isLearnedPlanner(const std::string& name) {
  const RegisteredPlanner* entry = findPlanner(name);
  return entry && entry->learned;
}

std::unique_ptr<Planner> makePlanner(const std::string& name, const PlannerOptions& options) {
  const RegisteredPlanner* entry = findPlanner(name);
  if (!entry) {
    std::string known;
    for (const std::string& n : plannerNames()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("--algo '" + name + "' is not a planner; choose one of " + known);
  }
  if (!entry->learned && options.learnedOnly()) {
    throw InputError("--algo " + name +
                     ": a model, --search or --repair is only for learned planners");
  }
  return entry->factory(options);
}

}  // namespace hcpp::planner
