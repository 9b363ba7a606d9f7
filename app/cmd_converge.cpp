// `wheg converge`: a convergence study (docs/validation.md). The study's scenarios run, with
// the same trial seeds, once per model variant; every paper metric is printed with its
// standard error and its difference from the reference variant, and a variant claimed to
// agree (`must_agree`) fails --check when one of its metrics lies outside the band.

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include <wheg/controllers/host.hpp>
#include <wheg/engine/convergence.hpp>
#include <wheg/engine/scenario.hpp>
#include <wheg/engine/scenario_runner.hpp>
#include <wheg/engine/world.hpp>

#include "command.hpp"

namespace wheg::app {
namespace {

constexpr const char* kName = "converge";

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string number_text(double x) {
  if (!std::isfinite(x)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.4g", x);
  return buf;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

// One variant's run: the results of every scenario and what it cost.
struct VariantRun {
  const engine::ModelVariant* variant = nullptr;
  std::vector<engine::PreparedScenario> prepared;
  engine::RunReport report;
  double cpu_s = 0.0;
  double wall_s = 0.0;
};

struct Cell {
  std::optional<engine::Estimate> estimate;
  std::optional<engine::Comparison> comparison;  // unset for the reference itself
};

Cell cell_of(const VariantRun& run, const VariantRun& reference, std::size_t scenario,
             std::string_view metric) {
  Cell c;
  c.estimate = engine::estimate(run.report.scenarios[scenario], metric);
  if (&run == &reference || !c.estimate) return c;
  const auto ref = engine::estimate(reference.report.scenarios[scenario], metric);
  if (ref) c.comparison = engine::compare(*c.estimate, *ref);
  return c;
}

std::string cell_text(const Cell& c) {
  if (!c.estimate) return "";
  std::string s = number_text(c.estimate->value) + " +- " + number_text(c.estimate->standard_error);
  if (c.estimate->count) {
    s = std::to_string(*c.estimate->count) + "/" + std::to_string(c.estimate->trials);
  }
  if (c.comparison) {
    s += c.comparison->within ? "" : " OUT (" + number_text(c.comparison->difference) + ")";
  }
  return s;
}

nlohmann::json estimate_json(const Cell& c) {
  nlohmann::json j;
  const auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  j["value"] = num(c.estimate->value);
  j["standard_error"] = num(c.estimate->standard_error);
  j["trials"] = c.estimate->trials;
  if (c.estimate->count) j["count"] = *c.estimate->count;
  if (c.comparison) {
    j["difference"] = num(c.comparison->difference);
    j["band"] = num(c.comparison->band);
    j["within"] = c.comparison->within;
  }
  return j;
}

}  // namespace

const char* cmd_converge_summary() {
  return "convergence study: paper metrics over model variants against the exact reference";
}

int cmd_converge(CommandContext& ctx) {
  if (ctx.args.wants_help()) {
    ctx.out << "usage: wheg converge [STUDY] [--trials N] [--duration S] [--variants A,B]\n"
               "                     [--scenarios A,B] [--jobs J] [--out DIR] [--check]\n"
               "Runs a convergence study (docs/validation.md; default: the study named\n"
               "\"convergence\" in assets/studies/): every scenario it lists, with the same\n"
               "trial seeds, once per model variant (axle, physics step, bushing settings,\n"
               "fidelity). Prints every paper metric as mean +- standard error over the trials,\n"
               "marks OUT (with the difference) where a variant lies outside the band of the\n"
               "reference (two combined standard errors; rates: one trial in n), and the cost\n"
               "of each variant in simulated seconds per CPU second. --trials and --duration\n"
               "override the study's; --variants and --scenarios run a subset (the reference\n"
               "always runs). --out writes convergence.json and convergence.md. --check: exit 1\n"
               "when a variant marked must_agree lies outside the band or a trial faults.\n";
    return kExitOk;
  }
  const unsigned cores = std::max(1U, std::thread::hardware_concurrency());
  const std::string study_spec =
      ctx.args.positional().empty() ? "convergence" : ctx.args.positional().front();
  auto trials = ctx.args.integer_or("trials", 0, 1, 1000);
  auto jobs = ctx.args.integer_or("jobs", static_cast<long long>(cores), 1, 256);
  auto duration = ctx.args.number_or("duration", 0.0, Range::closed(1.0, 3600.0));
  const auto variant_filter = split_list(ctx.args.text_or("variants", ""));
  const auto scenario_filter = split_list(ctx.args.text_or("scenarios", ""));
  const auto out_dir = ctx.args.text("out");
  const bool check = ctx.args.present("check");
  if (auto s = ctx.args.finish(); !s) return report_bad_input(ctx, kName, s.error());
  if (!trials) return report_bad_input(ctx, kName, trials.error());
  if (!jobs) return report_bad_input(ctx, kName, jobs.error());
  if (!duration) return report_bad_input(ctx, kName, duration.error());
  if (ctx.args.positional().size() > 1) {
    return report_bad_input(ctx, kName, Error{"give one study", "STUDY"});
  }

  // --- the study, its scenarios and the variants to run, all checked first ---------------
  auto file = engine::resolve_study(ctx.paths.asset_dir, study_spec);
  if (!file) return report_bad_input(ctx, kName, file.error());
  auto loaded = engine::load_study(*file);
  if (!loaded) return report_bad_input(ctx, kName, loaded.error());
  engine::ConvergenceStudy study = std::move(loaded).value();
  if (ctx.args.text("trials")) study.trials = static_cast<int>(*trials);
  if (ctx.args.text("duration")) study.duration_s = *duration;

  std::vector<const engine::ModelVariant*> variants;
  for (const auto& v : study.variants) {
    const bool wanted =
        variant_filter.empty() || v.name == study.reference ||
        std::find(variant_filter.begin(), variant_filter.end(), v.name) != variant_filter.end();
    if (wanted) variants.push_back(&v);
  }
  for (const auto& name : variant_filter) {
    if (std::none_of(variants.begin(), variants.end(),
                     [&name](const auto* v) { return v->name == name; })) {
      return report_bad_input(ctx, kName,
                              Error{"no variant \"" + name + "\" in the study", "--variants"});
    }
  }

  const auto registry = controllers::Registry::scan(ctx.paths.plugin_dirs);
  const engine::ControllerFactory factory =
      [&registry](const std::string& name, const engine::ControllerParams& params,
                  const RobotDescription& robot) { return registry.create(name, robot, params); };
  engine::PrepareOptions prep;
  prep.asset_dir = ctx.paths.asset_dir;
  prep.control_period_s = engine::RunOptions{}.control_period_s;
  prep.trials = study.trials;

  std::vector<engine::PreparedScenario> base;
  for (const auto& entry : study.scenarios) {
    const std::filesystem::path path = file->parent_path() / entry;
    auto read = engine::load_scenario(path);
    if (!read) return report_bad_input(ctx, kName, read.error());
    engine::Scenario scenario = std::move(read).value();
    if (!scenario_filter.empty() && std::find(scenario_filter.begin(), scenario_filter.end(),
                                              scenario.name) == scenario_filter.end()) {
      continue;
    }
    if (study.duration_s) {
      if (*study.duration_s <= scenario.metrics_from_s + 1.0) {
        return report_bad_input(
            ctx, kName,
            Error{"must leave at least 1 s after " + scenario.name + "'s metrics_from_s (" +
                      number_text(scenario.metrics_from_s) + " s)",
                  "--duration"});
      }
      scenario.duration_s = *study.duration_s;
    }
    auto prepared = engine::prepare_scenario(scenario, prep, factory);
    if (!prepared) return report_bad_input(ctx, kName, prepared.error());
    base.push_back(std::move(prepared).value());
  }
  if (base.empty()) {
    return report_bad_input(ctx, kName,
                            Error{"matches none of the study's scenarios", "--scenarios"});
  }

  // Every variant must build a world for every scene (a bushing too stiff for the step is
  // refused here, with its limit, rather than in the trials).
  for (const auto* v : variants) {
    for (const auto& p : base) {
      const engine::PreparedScenario run = engine::with_variant(p, *v);
      engine::WorldOptions options;
      options.fidelity = run.fidelity;
      auto world = engine::World::create(run.robot, run.scene, options);
      if (!world) {
        return report_bad_input(ctx, kName,
                                Error{world.error().describe(),
                                      "variant " + v->name + ", scenario " + run.scenario.name});
      }
    }
  }

  // --- run: one variant after the other, each over every scenario on J workers -------------
  std::size_t trial_count = 0;
  for (const auto& p : base) trial_count += static_cast<std::size_t>(p.scenario.trials);
  ctx.err << "wheg converge: " << study.name << ", " << base.size() << " scenarios x "
          << variants.size() << " variants, " << trial_count * variants.size() << " trials on "
          << *jobs << " workers\n";
  std::vector<VariantRun> runs(variants.size());
  const VariantRun* reference = nullptr;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    VariantRun& run = runs[i];
    run.variant = variants[i];
    for (const auto& p : base) run.prepared.push_back(engine::with_variant(p, *variants[i]));
    engine::RunOptions options;
    options.jobs = static_cast<int>(*jobs);
    const double cpu0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    run.report = engine::run_scenarios(run.prepared, options, factory);
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.cpu_s = cpu_seconds() - cpu0;
    ctx.err << "  " << run.variant->name << ": " << number_text(run.report.simulated_s)
            << " s simulated in " << number_text(run.cpu_s) << " CPU s ("
            << number_text(run.report.simulated_s / run.cpu_s) << "x real time per core)\n";
    if (run.variant->name == study.reference) reference = &run;
  }

  // --- report -------------------------------------------------------------------------------
  const auto& metrics = engine::study_metrics();
  nlohmann::json doc;
  doc["study"] = study.name;
  doc["reference"] = study.reference;
  doc["trials"] = study.trials;
  std::ostringstream md;
  md << "Study `" << study.name << "`, " << study.trials << " trials per scenario, reference `"
     << study.reference << "`. Mean +- standard error; OUT: outside the band (difference).\n";
  bool all_agree = true;
  std::size_t faults = 0;
  for (std::size_t s = 0; s < base.size(); ++s) {
    const auto& scenario = base[s].scenario;
    ctx.out << "\n" << scenario.name << "\n";
    md << "\n**" << scenario.name << "**\n\n| variant |";
    std::vector<std::string_view> applicable;
    for (const auto& m : metrics) {
      if (engine::estimate(reference->report.scenarios[s], m.name)) applicable.push_back(m.name);
    }
    for (auto m : applicable) md << " " << m << " |";
    md << "\n|---|";
    for (std::size_t k = 0; k < applicable.size(); ++k) md << "---|";
    md << "\n";
    for (const auto& run : runs) {
      nlohmann::json& jv = doc["scenarios"][scenario.name][run.variant->name];
      ctx.out << "  " << run.variant->name << (run.variant->must_agree ? " (must agree)" : "")
              << "\n";
      md << "| " << run.variant->name << " |";
      for (auto m : applicable) {
        const Cell c = cell_of(run, *reference, s, m);
        if (!c.estimate) {
          md << " |";
          continue;
        }
        ctx.out << "    " << m << " " << cell_text(c) << "\n";
        md << " " << cell_text(c) << " |";
        jv[std::string(m)] = estimate_json(c);
        if (run.variant->must_agree && c.comparison && !c.comparison->within) all_agree = false;
      }
      md << "\n";
      for (const auto& t : run.report.scenarios[s].trials) {
        if (t.error.empty()) continue;
        ++faults;
        if (run.variant->must_agree) all_agree = false;
        ctx.out << "    trial " << t.index << ": " << t.error << "\n";
        jv["faults"].push_back(t.error);
      }
    }
  }
  md << "\n| variant | simulated s | CPU s | real time per core |\n|---|---|---|---|\n";
  ctx.out << "\ncost (simulated seconds per CPU second, " << *jobs << " workers)\n";
  for (const auto& run : runs) {
    const double rtf = run.report.simulated_s / run.cpu_s;
    ctx.out << "  " << run.variant->name << ": " << number_text(rtf) << "x\n";
    md << "| " << run.variant->name << " | " << number_text(run.report.simulated_s) << " | "
       << number_text(run.cpu_s) << " | " << number_text(rtf) << "x |\n";
    doc["cost"][run.variant->name] = {
        {"simulated_s", run.report.simulated_s}, {"cpu_s", run.cpu_s}, {"wall_s", run.wall_s}};
  }
  if (out_dir) {
    std::error_code ec;
    std::filesystem::create_directories(*out_dir, ec);
    std::ofstream(std::filesystem::path(*out_dir) / "convergence.json") << doc.dump(2) << "\n";
    std::ofstream(std::filesystem::path(*out_dir) / "convergence.md") << md.str();
    if (!std::filesystem::is_regular_file(std::filesystem::path(*out_dir) / "convergence.md", ec)) {
      return report_bad_input(ctx, kName, Error{"cannot write there", "--out"});
    }
  }
  ctx.out << "\n"
          << (faults ? std::to_string(faults) + " trials faulted; " : std::string())
          << (all_agree ? "every must_agree variant lies inside the band"
                        : "a must_agree variant lies outside the band")
          << "\n";
  return check && !all_agree ? kExitFailed : kExitOk;
}

}  // namespace wheg::app
