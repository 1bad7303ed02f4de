// fj-sweep: the Monte Carlo robustness study (docs/comparison.md).
//   fj-sweep [--controllers A,B] [--trajectories paper,p2p] [--levels 0,0.1,0.3]
//            [--motor-coulomb-Nm 0,0.2] [--friction-compensation]
//            [--trials-per-cell N] [--duration S] [--seed S] [--shard I/N] [--out FILE]
//            [--scenarios NAME,...] [--interaction] [--observer-gain-per-s K]
//            [--contact-threshold-Nm C] [--collision-threshold-Nm D]
//   fj-sweep --merge OUT SHARD_FILE...
// Writes one JSON object per trial (JSON lines) for the trials with index = I mod N; --merge
// checks and joins shard files into one table sorted by trial. A progress bar goes to stderr
// when it is a terminal; otherwise the tool is quiet. Bad options: one line, exit status 2.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "fj/sim/serial_chains.hpp"
#include "fj/sim/sweep.hpp"

namespace {

void draw_progress(std::size_t done, std::size_t total) {
  const int width = 40;
  const double f = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const int filled = static_cast<int>(f * width);
  std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu trials", filled, "########################################",
               width - filled, "", done, total);
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

struct Shard {
  std::size_t index = 0, count = 1;
};

Shard parse_shard(const std::string& s) {
  Shard sh;
  const auto slash = s.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(s);
    std::size_t used_i = 0, used_n = 0;
    sh.index = std::stoul(s.substr(0, slash), &used_i);
    sh.count = std::stoul(s.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != s.size() - slash - 1) throw std::invalid_argument(s);
  } catch (const std::exception&) {
    throw CLI::ValidationError("--shard", "expected I/N, got '" + s + "'");
  }
  if (sh.count == 0 || sh.index >= sh.count)
    throw CLI::ValidationError("--shard", "needs 0 <= I < N, got '" + s + "'");
  return sh;
}

void write_rows(const std::vector<nlohmann::json>& rows, const std::string& path) {
  std::ofstream out(path);
  for (const auto& r : rows) out << r.dump() << '\n';
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-sweep: Monte Carlo comparison of the controllers under mismatch, quantisation, "
               "CAN latency and loss"};
  fj::sim::SweepConfig cfg;
  std::string shard_arg = "0/1";
  std::string out_path = "sweep.jsonl";
  std::vector<std::string> merge;
  app.add_option("--controllers", cfg.controllers, "controllers (default: all)")
      ->delimiter(',')
      ->check(CLI::IsMember(fj::sim::controller_types()));
  app.add_option("--trajectories", cfg.trajectories, "scenario sets <controller>-<trajectory>")
      ->delimiter(',')
      ->check(CLI::IsMember({"paper", "p2p"}));
  app.add_option("--levels", cfg.mismatch_levels, "mismatch half-widths, factors in [1-l, 1+l]")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 0.9));
  app.add_option("--counts-per-rev", cfg.counts_per_rev_choices, "link encoder resolutions drawn from")
      ->delimiter(',')
      ->check(CLI::Range(2.0, 2147483647.0));
  app.add_option("--latencies-us", cfg.latency_us_choices, "CAN latencies drawn from [us]")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--losses", cfg.drop_probability_choices, "frame-loss probabilities drawn from")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--motor-coulomb-Nm", cfg.motor_coulomb_Nm_levels,
                 "the friction axis: motor Coulomb friction on every joint [N m] (default 0: none)")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1e4));
  app.add_flag("--friction-compensation", cfg.friction_compensation,
               "the laws' friction feed-forward, its level off by a factor in [1-l, 1+l] (not the paper's laws)");
  app.add_option("--trials-per-cell", cfg.trials_per_cell, "trials per controller, trajectory, level, friction")
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", cfg.duration_s, "simulated seconds per trial")->check(CLI::PositiveNumber);
  app.add_option("--seed", cfg.seed, "base seed; trial i uses (seed, i)");
  app.add_option("--settle", cfg.settle_s, "error metrics over t >= this [s]")->check(CLI::NonNegativeNumber);
  app.add_option("--fail-error", cfg.fail_error_rad, "failed if settled max |e| exceeds this [rad]")
      ->check(CLI::PositiveNumber);
  auto* scen = app.add_option("--scenarios", cfg.scenarios,
                               "scenarios (names or paths), each a cell, instead of the controller-trajectory grid")
                   ->delimiter(',');
  scen->excludes(app.get_option("--controllers"))->excludes(app.get_option("--trajectories"));
  app.add_flag("--interaction", cfg.interaction,
               "the interaction monitor in every trial (the scenario's interaction block)");
  app.add_option("--observer-gain-per-s", cfg.observer_gain_per_s,
                 "the monitor's K_O [1/s], one value or one per joint (implies --interaction)")
      ->delimiter(',');
  app.add_option("--contact-threshold-Nm", cfg.contact_threshold_Nm,
                 "the monitor's contact levels [N m], one value or one per joint (implies --interaction)")
      ->delimiter(',');
  app.add_option("--collision-threshold-Nm", cfg.collision_threshold_Nm,
                 "the monitor's collision levels [N m], one value or one per joint (implies --interaction)")
      ->delimiter(',');
  app.add_option("--shard", shard_arg, "run the trials with index = I mod N");
  app.add_option("--out", out_path, "output file (JSON lines)");
  app.add_option("--merge", merge, "OUT SHARD_FILE...: merge shard files into OUT")->expected(2, -1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fj-sweep: %s\n", e.what());
    return 2;
  }

  try {
    if (!merge.empty()) {
      const std::vector<std::string> files(merge.begin() + 1, merge.end());
      write_rows(fj::sim::merge_rows(files), merge.front());
      return 0;
    }
    fj::sim::enable_serial_chains();  // the arms from a URDF (iiwa14-move and the like)
    const Shard shard = parse_shard(shard_arg);
    const auto trials = fj::sim::make_trials(cfg);
    std::vector<const fj::sim::Trial*> mine;
    for (const auto& t : trials)
      if (t.index % shard.count == shard.index) mine.push_back(&t);
    const bool tty = isatty(STDERR_FILENO) != 0;
    std::ofstream out(out_path);
    if (!out) throw std::runtime_error(out_path + ": cannot write");
    for (std::size_t k = 0; k < mine.size(); ++k) {
      if (tty) draw_progress(k, mine.size());
      nlohmann::json row = fj::sim::run_trial(cfg, *mine[k]);
      row["trials_total"] = trials.size();
      out << row.dump() << '\n';
    }
    if (tty) draw_progress(mine.size(), mine.size());
    if (!out) throw std::runtime_error(out_path + ": write failed");
  } catch (const CLI::ValidationError& e) {
    std::fprintf(stderr, "fj-sweep: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fj-sweep: %s\n", e.what());
    return 2;
  }
  return 0;
}
