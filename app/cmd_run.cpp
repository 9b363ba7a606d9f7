// `wheg run`: headless scenarios (docs/scenarios.md). Every file is read, resolved and
// checked (robot, scene, controller installed, parameters, every command of the timeline)
// before the first trial starts; then the trials run on --jobs workers and the results go
// to --out: summary.json, one SVG per scenario, one CSV per trial, and optionally JUnit XML.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <set>
#include <thread>

#include <wheg/controllers/host.hpp>
#include <wheg/engine/scenario.hpp>
#include <wheg/engine/scenario_report.hpp>
#include <wheg/engine/scenario_runner.hpp>
#include <wheg/engine/svg_report.hpp>

#include "command.hpp"

namespace wheg::app {
namespace {

constexpr const char* kName = "run";

Status write_file(const std::filesystem::path& file, const std::string& text) {
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return Error{"cannot write", file.string()};
  return {};
}

std::string fixed(double x, int digits) {
  if (!std::isfinite(x)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, x);
  return buf;
}

std::string clock_text(double s) {
  const auto total = static_cast<long long>(s);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%lld:%02lld", total / 60, total % 60);
  return buf;
}

double mean_of(const engine::ScenarioResult& r, std::string_view metric) {
  std::vector<double> v;
  for (const auto& t : r.metrics.trials) v.push_back(engine::trial_number(t, metric));
  return engine::spread(v).mean;
}

}  // namespace

const char* cmd_run_summary() {
  return "run scenario files headless: metrics, figures, JUnit (exit 1 if an expectation fails)";
}

int cmd_run(CommandContext& ctx) {
  if (ctx.args.wants_help()) {
    ctx.out
        << "usage: wheg run PATH... [--trials N] [--jobs J] [--seed S]\n"
           "                [--fidelity articulated|reduced] [--out DIR] [--junit FILE]\n"
           "                [--axle automatic|hinge|bushing] [--csv all|none]\n"
           "Runs scenario files (docs/scenarios.md), or every *.json under a folder, as fast\n"
           "as the CPU allows. Every file is checked before the first trial starts (types,\n"
           "unknown keys, robot and scene files, reachable heights, the controller installed\n"
           "and accepting its parameters and commands). --trials, --seed and --fidelity\n"
           "override every scenario's, --axle the axle of every scene (docs/validation.md:\n"
           "hinge is the exact one); --jobs (default: the number of cores) runs trials in\n"
           "parallel, with results independent of it. Writes to --out (default wheg-run/):\n"
           "summary.json, <scenario>.svg, <scenario>/trial-NN.csv (unless --csv none); --junit\n"
           "writes a JUnit XML report. A progress line goes to a terminal's stderr.\n"
           "Exit 0 when every expectation holds, 1 when one fails (or a trial faults), 2 for\n"
           "bad input.\n";
    return kExitOk;
  }
  const unsigned cores = std::max(1U, std::thread::hardware_concurrency());
  auto trials = ctx.args.integer_or("trials", 0, 0, 1000);
  auto jobs = ctx.args.integer_or("jobs", static_cast<long long>(cores), 1, 256);
  auto seed = ctx.args.integer_or("seed", -1, -1, 2'000'000'000LL);
  const auto fidelity_text = ctx.args.text("fidelity");
  const auto axle_text = ctx.args.text("axle");
  const std::filesystem::path out_dir = ctx.args.text_or("out", "wheg-run");
  const auto junit = ctx.args.text("junit");
  const std::string csv = ctx.args.text_or("csv", "all");
  if (auto s = ctx.args.finish(); !s) return report_bad_input(ctx, kName, s.error());
  if (!trials) return report_bad_input(ctx, kName, trials.error());
  if (!jobs) return report_bad_input(ctx, kName, jobs.error());
  if (!seed) return report_bad_input(ctx, kName, seed.error());
  if (csv != "all" && csv != "none") {
    return report_bad_input(ctx, kName, Error{"must be all or none", "--csv"});
  }
  if (ctx.args.text("trials") && *trials < 1) {
    return report_bad_input(ctx, kName, Error{"must be at least 1", "--trials"});
  }
  engine::PrepareOptions prep;
  prep.asset_dir = ctx.paths.asset_dir;
  // The pre-check feeds the controller the period the trials run at.
  prep.control_period_s = engine::RunOptions{}.control_period_s;
  if (*trials > 0) prep.trials = static_cast<int>(*trials);
  if (*seed >= 0) prep.seed = static_cast<std::uint64_t>(*seed);
  if (fidelity_text) {
    prep.fidelity = engine::parse_fidelity(*fidelity_text);
    if (!prep.fidelity) {
      return report_bad_input(ctx, kName, Error{"must be articulated or reduced", "--fidelity"});
    }
  }
  std::optional<engine::AxleModel> axle;
  if (axle_text) {
    axle = engine::parse_axle_model(*axle_text);
    if (!axle) {
      return report_bad_input(ctx, kName, Error{"must be automatic, hinge or bushing", "--axle"});
    }
  }
  if (ctx.args.positional().empty()) {
    return report_bad_input(ctx, kName, Error{"give scenario files or folders", "PATH"});
  }

  // --- everything is read and checked before any work starts ----------------------------
  std::vector<std::filesystem::path> files;
  for (const auto& p : ctx.args.positional()) {
    auto found = engine::scenario_files(p);
    if (!found) return report_bad_input(ctx, kName, found.error());
    files.insert(files.end(), found->begin(), found->end());
  }
  const auto registry = controllers::Registry::scan(ctx.paths.plugin_dirs);
  const engine::ControllerFactory factory =
      [&registry](const std::string& name, const engine::ControllerParams& params,
                  const RobotDescription& robot) { return registry.create(name, robot, params); };

  std::vector<engine::PreparedScenario> prepared;
  std::set<std::string> names;
  int bad = 0;
  for (const auto& f : files) {
    auto s = engine::load_scenario(f);
    if (!s) {
      report_bad_input(ctx, kName, s.error());
      ++bad;
      continue;
    }
    if (!names.insert(s->name).second) {
      report_bad_input(ctx, kName,
                       Error{"another scenario of this run has the name \"" + s->name +
                                 "\" (outputs are named after the file)",
                             f.string()});
      ++bad;
      continue;
    }
    auto p = engine::prepare_scenario(*s, prep, factory);
    if (!p) {
      report_bad_input(ctx, kName, p.error());
      ++bad;
      continue;
    }
    if (axle) p.value().scene.physics.axle = *axle;
    prepared.push_back(std::move(p).value());
  }
  if (bad > 0) {
    ctx.err << "wheg run: " << bad << " of " << files.size()
            << " scenario files refused; nothing was run\n";
    return kExitBadInput;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir, ec)) {
    return report_bad_input(ctx, kName, Error{"cannot create the output folder", "--out"});
  }

  // --- run ------------------------------------------------------------------------------
  engine::RunOptions options;
  options.jobs = static_cast<int>(*jobs);
  if (csv == "all") options.out_dir = out_dir;
  const bool tty = isatty(STDERR_FILENO) == 1;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t total_trials = 0;
  for (const auto& p : prepared) total_trials += static_cast<std::size_t>(p.scenario.trials);
  ctx.err << "wheg run: " << prepared.size() << " scenarios, " << total_trials << " trials on "
          << options.jobs << " worker" << (options.jobs == 1 ? "" : "s") << "\n";
  if (tty) {
    options.progress = [&ctx, t0](const engine::RunProgress& p) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = p.trials_done > 0 ? elapsed / static_cast<double>(p.trials_done) *
                                                 static_cast<double>(p.trials_total - p.trials_done)
                                           : 0.0;
      ctx.err << "\r\033[K[" << p.trials_done << "/" << p.trials_total << " trials, "
              << p.scenarios_done << "/" << p.scenarios_total << " scenarios] "
              << clock_text(elapsed) << " elapsed, ~" << clock_text(eta) << " left  "
              << p.last_scenario << std::flush;
    };
  }
  const engine::RunReport report = engine::run_scenarios(prepared, options, factory);
  if (tty) ctx.err << "\r\033[K";

  // --- report ---------------------------------------------------------------------------
  int write_errors = 0;
  auto write = [&](const std::filesystem::path& file, const std::string& text) {
    if (auto s = write_file(file, text); !s) {
      ctx.err << "wheg run: " << s.error().describe() << "\n";
      ++write_errors;
    }
  };
  write(out_dir / "summary.json", engine::summary_json(report));
  for (const auto& r : report.scenarios) {
    write(out_dir / (r.prepared->scenario.name + ".svg"), engine::svg_report(r));
  }
  if (junit) write(*junit, engine::junit_xml(report));

  std::size_t failed = 0;
  for (const auto& r : report.scenarios) {
    const auto& s = r.prepared->scenario;
    if (!r.passed) ++failed;
    ctx.out << (r.passed ? "PASS " : "FAIL ") << s.name << "  h "
            << fixed(mean_of(r, "height_mean_m") * 100, 2) << " cm sd "
            << fixed(mean_of(r, "height_sd_m") * 100, 2) << " cm  v "
            << fixed(mean_of(r, "speed_mean_m_s") * 100, 1) << " cm/s  var "
            << fixed(r.metrics.final_position_variance_m2 * 1e4, 1) << " cm^2";
    if (r.metrics.obstacle_crossed_fraction) {
      ctx.out << "  crossed " << fixed(*r.metrics.obstacle_crossed_fraction * 100, 0) << " %";
    }
    ctx.out << "\n";
    for (const auto& t : r.trials) {
      if (!t.error.empty()) ctx.out << "    trial " << t.index << ": " << t.error << "\n";
      if (!t.stopped.empty()) {
        ctx.out << "    trial " << t.index << " stopped: " << t.stopped << "\n";
      }
    }
    for (const auto& e : r.expectations) {
      if (!e.passed) ctx.out << "    expected " << e.message << "\n";
    }
  }
  ctx.out << (report.passed ? "passed" : "FAILED") << ": " << report.scenarios.size() - failed
          << " of " << report.scenarios.size() << " scenarios; " << fixed(report.simulated_s, 0)
          << " s simulated in " << fixed(report.wall_s, 1) << " s on " << report.jobs << " worker"
          << (report.jobs == 1 ? "" : "s") << "; results in " << out_dir.string() << "\n";
  if (write_errors > 0) return kExitBadInput;
  return report.passed ? kExitOk : kExitFailed;
}

}  // namespace wheg::app
