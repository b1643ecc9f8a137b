// sbmpc: command-line planner (see docs/scenario-format.md, "Command line").
//
//   sbmpc plan SCENARIO.json [-o RESULT.json]
//   sbmpc batch FILES... --out DIR [--jobs N]
//   sbmpc simulate SCENARIO.json --controls FILE.json [-o OUT.json]
//   sbmpc run SCENARIO.json [-o RUN.json]
//   sbmpc view SCENARIO.json [RESULT_OR_RUN.json ...] -o VIEW.html
//
// Exit status: 0 success (plan: status success; simulate: it ran; batch: every
// scenario planned with status success), 1 planned without success (no_path /
// limit_reached; the result is still written; batch: some scenario did not
// succeed), 2 bad input (rejected scenario or controls file, missing file,
// bad command-line arguments, unwritable output; batch: any file rejected),
// 130 / 143 batch interrupted by SIGINT / SIGTERM (no new file is started,
// the running ones finish; every result file present is complete).
// Without -o, plan and simulate print the result JSON on stdout; messages
// go to stderr. Nothing is allowed to escape main: every error maps to 2.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <numeric>
#include <optional>
#include <sbmpc/io/closed_loop.hpp>
#include <sbmpc/io/result.hpp>
#include <type_traits>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/io/view.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace io = sbmpc::io;

constexpr int exit_success = 0;
constexpr int exit_not_success = 1;
constexpr int exit_bad_input = 2;

void print_error(const std::string& where, const std::string& what) {
  std::cerr << "sbmpc: " << where << ": " << what << '\n';
}

/// `--strict`: unknown fields are errors (exit 2) instead of warnings.
io::ParseOptions parse_options;

/// "sbmpc: FILE: warning: <field>: unknown field, ignored (...)" for each warning.
std::string warning_lines(const std::string& file, const std::vector<io::ParseWarning>& warnings) {
  std::string s;
  for (const auto& w : warnings) s += "sbmpc: " + file + ": warning: " + w.message + "\n";
  return s;
}

/// load_scenario() with --strict, its warnings printed on stderr (also when it throws).
io::Scenario load_scenario_warn(const std::string& path) {
  std::vector<io::ParseWarning> warnings;
  try {
    io::Scenario s = io::load_scenario(path, parse_options, &warnings);
    std::cerr << warning_lines(path, warnings);
    return s;
  } catch (...) {
    std::cerr << warning_lines(path, warnings);
    throw;
  }
}

/// load_scenario_warn(), with a rejection printed as "sbmpc: FILE: <field>: <reason>" (then nullopt: exit 2).
std::optional<io::Scenario> load_scenario_or_report(const std::string& path) {
  try {
    return load_scenario_warn(path);
  } catch (const io::ScenarioError& e) {
    print_error(path, e.what());
    return std::nullopt;
  }
}

/// Print to stdout (no path or "-") or write atomically to `out`.
void emit(const io::Result& r, const std::string& out) {
  if (out.empty() || out == "-") {
    std::cout << io::result_to_json(r) << std::flush;
  } else {
    io::write_result(r, out);
  }
}

std::string describe(const io::Result& r) {
  std::ostringstream s;
  s << r.scenario << ": " << io::to_string(r.status);
  if (r.status == io::ResultStatus::simulated && r.simulation) {
    if (r.simulation->violation) {
      s << ", violation " << io::to_string(r.simulation->violation->kind) << " at t = " << r.simulation->violation->t;
    } else {
      s << ", no violation";
    }
    s << ", goal " << (r.simulation->goal_reached ? "reached" : "not reached");
  } else {
    if (r.status == io::ResultStatus::success) s << ", cost " << r.cost << ", path length " << r.path_length;
    s << ", " << r.expansions << " expansions, " << r.planning_time_s << " s";
  }
  return s.str();
}

// ---------------------------------------------------------------------------
// plan
// ---------------------------------------------------------------------------
int cmd_plan(const std::string& scenario_path, const std::string& out, bool quiet) {
  io::Result result;
  try {
    result = io::plan_scenario(load_scenario_warn(scenario_path));
  } catch (const io::ScenarioError& e) {
    print_error(scenario_path, e.what());
    return exit_bad_input;
  }
  try {
    emit(result, out);
  } catch (const std::exception& e) {
    print_error("-o", e.what());
    return exit_bad_input;
  }
  if (!quiet) std::cerr << "sbmpc: " << describe(result) << '\n';
  return result.status == io::ResultStatus::success ? exit_success : exit_not_success;
}

// ---------------------------------------------------------------------------
// simulate
// ---------------------------------------------------------------------------
int cmd_simulate(const std::string& scenario_path, const std::string& controls_path, const std::string& out,
                 bool quiet) {
  const std::optional<io::Scenario> scenario = load_scenario_or_report(scenario_path);
  if (!scenario) return exit_bad_input;
  io::ControlSequence controls;
  try {
    const int input_dim = scenario->visit([](const auto& s) { return std::decay_t<decltype(s)>::Model::input_dim; });
    std::vector<io::ParseWarning> warnings;
    try {
      controls = io::load_controls(controls_path, input_dim, parse_options, &warnings);
    } catch (...) {
      std::cerr << warning_lines(controls_path, warnings);
      throw;
    }
    std::cerr << warning_lines(controls_path, warnings);
  } catch (const io::ScenarioError& e) {
    print_error(controls_path, e.what());
    return exit_bad_input;
  }
  io::Result result;
  try {
    result = io::simulate_scenario(*scenario, controls);
  } catch (const io::ScenarioError& e) {
    print_error(scenario_path, e.what());
    return exit_bad_input;
  }
  try {
    emit(result, out);
  } catch (const std::exception& e) {
    print_error("-o", e.what());
    return exit_bad_input;
  }
  if (!quiet) std::cerr << "sbmpc: " << describe(result) << '\n';
  return exit_success;
}

// ---------------------------------------------------------------------------
// run (closed loop)
// ---------------------------------------------------------------------------
int cmd_run(const std::string& scenario_path, const std::string& out, bool quiet) {
  io::RunOutcome run;
  try {
    run = io::run_scenario(load_scenario_warn(scenario_path));
  } catch (const io::ScenarioError& e) {
    print_error(scenario_path, e.what());
    return exit_bad_input;
  } catch (const std::invalid_argument& e) {
    print_error(scenario_path, e.what());
    return exit_bad_input;
  }
  try {
    if (out.empty() || out == "-") std::cout << run.json << std::flush;
    else io::write_run(run, out);
  } catch (const std::exception& e) {
    print_error("-o", e.what());
    return exit_bad_input;
  }
  if (!quiet) std::cerr << "sbmpc: run " << scenario_path << ": " << sbmpc::control::to_string(run.status) << '\n';
  return run.status == sbmpc::control::RunStatus::goal_reached ? exit_success : exit_not_success;
}

// ---------------------------------------------------------------------------
// view (one self-contained HTML page: the scenario and its results / runs in 3-D)
// ---------------------------------------------------------------------------
int cmd_view(const std::string& scenario_path, const std::vector<std::string>& overlay_paths, const std::string& out,
             bool quiet) {
  const std::optional<io::Scenario> scenario = load_scenario_or_report(scenario_path);
  if (!scenario) return exit_bad_input;
  std::vector<io::ViewOverlay> overlays;
  std::string html;
  try {  // each overlay's errors read "<its path>: <field>: <reason>"
    for (const auto& p : overlay_paths) overlays.push_back(io::read_overlay(p));
    html = io::view_html(*scenario, overlays);
  } catch (const io::ScenarioError& e) {
    std::cerr << "sbmpc: " << e.what() << '\n';
    return exit_bad_input;
  }
  try {
    if (out == "-") std::cout << html << std::flush;
    else io::write_view(html, out);
  } catch (const std::exception& e) {
    print_error("-o", e.what());
    return exit_bad_input;
  }
  if (!quiet && out != "-")
    std::cerr << "sbmpc: view " << scenario_path << " with " << overlays.size() << " overlay"
              << (overlays.size() == 1 ? "" : "s") << " -> " << out << '\n';
  return exit_success;
}

// ---------------------------------------------------------------------------
// batch
// ---------------------------------------------------------------------------

/// The signal (SIGINT / SIGTERM) that interrupted the batch, 0 while none. The
/// handler only stores it (async-signal-safe: a lock-free atomic); the workers
/// read it before taking the next file.
std::atomic<int> batch_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_batch_signal(int sig) { batch_signal.store(sig, std::memory_order_relaxed); }

/// SIGINT and SIGTERM handled by on_batch_signal() while alive, the previous
/// dispositions restored after. SA_RESETHAND: a second signal has the default
/// effect (ends the process at once); SA_RESTART: file I/O is not cut short.
class BatchSignals {
 public:
  BatchSignals() {
    struct sigaction sa {};
    sa.sa_handler = on_batch_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~BatchSignals() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }
  BatchSignals(const BatchSignals&) = delete;
  BatchSignals& operator=(const BatchSignals&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

struct Outcome {
  enum class Kind { pending, planned, rejected, failed } kind = Kind::pending;
  io::ResultStatus status = io::ResultStatus::no_path;
  double planning_time_s = 0.0;
  double path_length = 0.0;
};

/// One result file name per input: the file stem; inputs whose stems collide
/// get their parent directory's name prepended (`table-4.3_000.json`), and any
/// remaining duplicate a numeric suffix.
std::vector<fs::path> result_paths(const std::vector<std::string>& files, const fs::path& dir) {
  std::map<std::string, int> stem_count;
  for (const auto& f : files) ++stem_count[fs::path(f).stem().string()];
  std::set<std::string> used;
  std::vector<fs::path> out;
  out.reserve(files.size());
  for (const auto& f : files) {
    const fs::path p(f);
    std::string name = p.stem().string();
    if (stem_count[name] > 1) {
      const std::string parent = fs::absolute(p).parent_path().filename().string();
      if (!parent.empty()) name = parent + "_" + name;
    }
    std::string unique = name;
    for (int k = 2; used.count(unique) != 0; ++k) unique = name + "_" + std::to_string(k);
    used.insert(unique);
    out.push_back(dir / (unique + ".json"));
  }
  return out;
}

/// Progress on stderr: a redrawn bar on a terminal, otherwise a line at every
/// 10% and at least every 10 s. Thread-safe.
class Progress {
 public:
  Progress(std::size_t total, bool quiet) : total_(total), tty_(::isatty(STDERR_FILENO) == 1), quiet_(quiet) {
    last_line_ = std::chrono::steady_clock::now();
    if (tty_ && !quiet_) draw();
  }

  /// A message about one file, printed above the bar.
  void message(const std::string& text) {
    std::lock_guard lock(mutex_);
    if (tty_ && !quiet_) std::cerr << "\r\x1b[2K";
    std::cerr << text << '\n';
    if (tty_ && !quiet_) draw();
  }

  void finished(const Outcome& o) {
    std::lock_guard lock(mutex_);
    ++done_;
    if (o.kind == Outcome::Kind::planned && o.status == io::ResultStatus::success) {
      ++ok_;
    } else if (o.kind == Outcome::Kind::planned) {
      ++not_ok_;
    } else {
      ++rejected_;
    }
    if (quiet_) return;
    if (tty_) {
      draw();
      if (done_ == total_) std::cerr << '\n';
      return;
    }
    const std::size_t decile = total_ == 0 ? 10 : done_ * 10 / total_;
    const auto now = std::chrono::steady_clock::now();
    if (decile != last_decile_ || done_ == total_ || now - last_line_ >= std::chrono::seconds(10)) {
      last_decile_ = decile;
      last_line_ = now;
      std::cerr << "sbmpc batch: " << done_ << "/" << total_ << " done (" << counts() << ")\n";
    }
  }

 private:
  [[nodiscard]] std::string counts() const {
    return "success " + std::to_string(ok_) + ", not success " + std::to_string(not_ok_) + ", rejected " +
           std::to_string(rejected_);
  }
  void draw() const {
    constexpr std::size_t width = 30;
    const std::size_t filled = total_ == 0 ? width : done_ * width / total_;
    std::cerr << "\r\x1b[2K[" << std::string(filled, '#') << std::string(width - filled, '.') << "] " << done_ << "/"
              << total_ << "  " << counts() << std::flush;
  }

  std::mutex mutex_;
  std::size_t total_;
  bool tty_;
  bool quiet_;
  std::size_t done_ = 0, ok_ = 0, not_ok_ = 0, rejected_ = 0;
  std::size_t last_decile_ = 0;
  std::chrono::steady_clock::time_point last_line_;
};

/// Plan one file with the thread's planner (its workspace is reused across files).
Outcome run_one(const std::string& file, const fs::path& out, Progress& progress, io::ScenarioPlanner& planner) {
  Outcome o;
  io::Result result;
  std::vector<io::ParseWarning> warnings;
  auto warn = [&] {  // one message per warning, above the progress bar
    for (const auto& w : warnings) progress.message("sbmpc: " + file + ": warning: " + w.message);
    warnings.clear();
  };
  try {
    io::Scenario scenario = io::load_scenario(file, parse_options, &warnings);
    warn();
    result = planner.plan(scenario);
  } catch (const io::ScenarioError& e) {
    warn();
    progress.message("sbmpc: " + file + ": " + e.what());
    o.kind = Outcome::Kind::rejected;
    return o;
  } catch (const std::exception& e) {
    progress.message("sbmpc: " + file + ": internal error: " + e.what());
    o.kind = Outcome::Kind::failed;
    return o;
  }
  try {
    io::write_result(result, out);
  } catch (const std::exception& e) {
    progress.message("sbmpc: " + file + ": " + e.what());
    o.kind = Outcome::Kind::failed;
    return o;
  }
  o.kind = Outcome::Kind::planned;
  o.status = result.status;
  o.planning_time_s = result.planning_time_s;
  o.path_length = result.path_length;
  return o;
}

int cmd_batch(const std::vector<std::string>& files, const std::string& out_dir, unsigned jobs, bool quiet) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    print_error("--out", "cannot create directory '" + out_dir + "'" + (ec ? ": " + ec.message() : ""));
    return exit_bad_input;
  }
  const std::vector<fs::path> outputs = result_paths(files, out_dir);
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code eq;
    if (fs::exists(outputs[i]) && fs::equivalent(outputs[i], files[i], eq)) {
      print_error("--out", "the result for '" + files[i] + "' would overwrite the scenario itself");
      return exit_bad_input;
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Outcome> outcomes(files.size());
  Progress progress(files.size(), quiet);
  std::atomic<std::size_t> next{0};
  const unsigned n_threads = std::max(1u, std::min<unsigned>(jobs, static_cast<unsigned>(files.size())));
  batch_signal.store(0);
  const BatchSignals signals;
  {
    std::vector<std::jthread> pool;
    pool.reserve(n_threads);
    for (unsigned t = 0; t < n_threads; ++t) {
      pool.emplace_back([&] {
        io::ScenarioPlanner planner;
        // After a signal no file is started; the one being planned finishes and is written.
        while (batch_signal.load(std::memory_order_relaxed) == 0) {
          const std::size_t i = next.fetch_add(1);
          if (i >= files.size()) break;
          Outcome o;
          try {
            o = run_one(files[i], outputs[i], progress, planner);
          } catch (...) {  // run_one catches std::exception; anything else still must not kill the batch
            o.kind = Outcome::Kind::failed;
          }
          outcomes[i] = o;
          progress.finished(o);
        }
      });
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int interrupted_by = batch_signal.load();

  // Summary on stdout.
  std::size_t success = 0, no_path = 0, limit = 0, rejected = 0, failed = 0, not_started = 0;
  std::vector<double> times;
  double length_sum = 0.0;
  for (const Outcome& o : outcomes) {
    switch (o.kind) {
      case Outcome::Kind::planned:
        times.push_back(o.planning_time_s);
        if (o.status == io::ResultStatus::success) {
          ++success;
          length_sum += o.path_length;
        } else if (o.status == io::ResultStatus::limit_reached) {
          ++limit;
        } else {
          ++no_path;
        }
        break;
      case Outcome::Kind::rejected:
        ++rejected;
        break;
      case Outcome::Kind::failed:
        ++failed;
        break;
      case Outcome::Kind::pending:  // only after a signal
        ++not_started;
        break;
    }
  }
  if (interrupted_by != 0) {
    // What finished (its result file, if any, is complete: written atomically), on stderr.
    std::ostringstream m;
    m << "sbmpc batch: interrupted by " << (interrupted_by == SIGINT ? "SIGINT" : "SIGTERM") << ": "
      << files.size() - not_started << " of " << files.size() << " files finished, " << not_started
      << " not started; finished:\n";
    for (std::size_t i = 0; i < files.size(); ++i) {
      const Outcome& o = outcomes[i];
      if (o.kind == Outcome::Kind::pending) continue;
      m << "  " << files[i] << ": ";
      if (o.kind == Outcome::Kind::planned) m << io::to_string(o.status) << " -> " << outputs[i].string();
      else m << (o.kind == Outcome::Kind::rejected ? "rejected" : "failed");
      m << '\n';
    }
    progress.message(m.str().substr(0, m.str().size() - 1));
  }
  const std::size_t total = files.size();
  std::ostringstream s;
  s << std::setprecision(6);
  s << "scenarios:      " << total << " (" << n_threads << " jobs, " << wall << " s wall clock)\n";
  s << "success:        " << success << " (" << std::fixed << std::setprecision(1)
    << (total == 0 ? 0.0 : 100.0 * static_cast<double>(success) / static_cast<double>(total)) << "% of all)\n"
    << std::defaultfloat << std::setprecision(6);
  s << "no_path:        " << no_path << "\n";
  s << "limit_reached:  " << limit << "\n";
  s << "rejected:       " << rejected << "\n";
  if (failed != 0) s << "failed:         " << failed << " (internal or output errors)\n";
  if (interrupted_by != 0) s << "not started:    " << not_started << " (interrupted)\n";
  if (times.empty()) {
    s << "planning time:  n/a (nothing planned)\n";
  } else {
    std::sort(times.begin(), times.end());
    const std::size_t n = times.size();
    const double mean = std::accumulate(times.begin(), times.end(), 0.0) / static_cast<double>(n);
    const double median = n % 2 == 1 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
    s << "planning time:  mean " << mean << " s, median " << median << " s (" << n << " planned)\n";
  }
  if (success == 0) {
    s << "path length:    n/a (no success)\n";
  } else {
    s << "path length:    mean " << length_sum / static_cast<double>(success) << " m (" << success << " successes)\n";
  }
  std::cout << s.str() << std::flush;

  if (interrupted_by != 0) return 128 + interrupted_by;  // 130 SIGINT, 143 SIGTERM
  if (rejected != 0 || failed != 0) return exit_bad_input;
  return success == total ? exit_success : exit_not_success;
}

int run(int argc, char** argv) {
  CLI::App app{"sbmpc: Sampling-Based Model Predictive Control planner for AUVs (Caldwell 2011)"};
  app.require_subcommand(1);
  app.fallthrough();  // -q is accepted after the subcommand too
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "No status lines or progress on stderr (errors and warnings are still printed)");
  app.add_flag("--strict", parse_options.strict,
               "Unknown fields in scenario and controls files are errors (exit 2), not warnings");

  std::string plan_scenario_path, plan_out;
  CLI::App* plan = app.add_subcommand("plan", "Plan one scenario; exit 0 success, 1 no_path/limit_reached, 2 rejected");
  plan->add_option("scenario", plan_scenario_path, "Scenario file (sbmpc-scenario/1)")->required();
  plan->add_option("-o,--output", plan_out, "Result file (default: JSON on stdout)");

  std::vector<std::string> batch_files;
  std::string batch_out;
  unsigned batch_jobs = std::max(1u, std::thread::hardware_concurrency());
  CLI::App* batch = app.add_subcommand(
      "batch",
      "Plan many scenarios in parallel, one result file each; exit 0 all success, 1 some not, 2 any rejected, "
      "130/143 interrupted by SIGINT/SIGTERM (no new file started, running ones finish, no partial files)");
  batch->add_option("files", batch_files, "Scenario files")->required();
  batch->add_option("--out", batch_out, "Directory for the result files (created if missing)")->required();
  batch->add_option("-j,--jobs", batch_jobs, "Worker threads (default: hardware concurrency)")
      ->check(CLI::Range(1u, 1024u))
      ->capture_default_str();

  std::string sim_scenario_path, sim_controls, sim_out;
  CLI::App* sim = app.add_subcommand("simulate", "Replay a control sequence open loop through a scenario's model");
  sim->add_option("scenario", sim_scenario_path, "Scenario file (sbmpc-scenario/1)")->required();
  sim->add_option("--controls", sim_controls, "File with controls, integrator, integration_step (e.g. a result)")
      ->required();
  sim->add_option("-o,--output", sim_out, "Output result file (default: JSON on stdout)");

  std::string run_scenario_path, run_out;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Run a scenario's closed loop (receding-horizon SBMPC); exit 0 goal_reached, 1 other ends, 2 rejected");
  run_cmd->add_option("scenario", run_scenario_path, "Scenario file with loop.max_time (sbmpc-scenario/1)")->required();
  run_cmd->add_option("-o,--output", run_out, "Run file, sbmpc-run/1 (default: JSON on stdout)");

  std::string view_scenario_path, view_out;
  std::vector<std::string> view_overlays;
  CLI::App* view = app.add_subcommand(
      "view", "Write an interactive 3-D view (one self-contained HTML file) of a scenario and its results or runs");
  view->add_option("scenario", view_scenario_path, "Scenario file (sbmpc-scenario/1)")->required();
  view->add_option("overlays", view_overlays, "Result (sbmpc-result/1) or run (sbmpc-run/1) files of this scenario");
  view->add_option("-o,--output", view_out, "HTML file to write (- for stdout)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? exit_success : exit_bad_input;
  }

  if (plan->parsed()) return cmd_plan(plan_scenario_path, plan_out, quiet);
  if (batch->parsed()) return cmd_batch(batch_files, batch_out, batch_jobs, quiet);
  if (sim->parsed()) return cmd_simulate(sim_scenario_path, sim_controls, sim_out, quiet);
  if (run_cmd->parsed()) return cmd_run(run_scenario_path, run_out, quiet);
  if (view->parsed()) return cmd_view(view_scenario_path, view_overlays, view_out, quiet);
  return exit_bad_input;  // unreachable: require_subcommand(1)
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "sbmpc: internal error: " << e.what() << '\n';
  } catch (...) {
    std::cerr << "sbmpc: internal error\n";
  }
  return exit_bad_input;
}
