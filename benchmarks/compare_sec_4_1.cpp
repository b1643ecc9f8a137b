// Section 4.1 head-to-head (Caldwell 2011, Tables 4.3 and 4.4): SBMPC against
// shrinking-horizon NMPC solved by SQP (MPC_SQ) and by a genetic algorithm
// (MPC_GA1, MPC_GA2), and against OMPL's kinodynamic planners (SST, RRT,
// KPIECE1), on the same scenario files, model (eq. 4.1), integration step,
// control period, bounds and 0.5 m goal region. Every method's executed
// controls are replayed and judged by the same function (baselines::judge).
//
// usage: compare_sec_4_1 [--family table-4.3|table-4.4|both] [--scenarios DIR]
//                        [--count N] [--methods a,b,...] [--ompl-time-limit S]
//                        [--generate DIR] [--seed S] [--out DIR] [--no-plot]
//                        [--expect FAMILY.METHOD=N,...]
//   --scenarios DIR   read DIR/*.json (one family) instead of the vendored public sets
//   --generate DIR    first write fresh section 4.1.1 / 4.1.2 scenario sets into
//                     DIR/<family>/NNN.json (seeded by --seed), then read them back
//   --methods         any of sbmpc, mpc_sq, mpc_ga1, mpc_ga2, sst, rrt, kpiece1
//   --expect          outcomes the run must reproduce (CTest): FAMILY.METHOD=N, the
//                     number of scenarios METHOD solves in FAMILY, e.g. table-4.3.sbmpc=2;
//                     exit status 1, naming each difference, when one differs
// Writes <out>/<family>_results.json (every run), <out>/<family>_table.md and a
// path plot of representative scenarios (Figs 4.1-4.3 analogues) as PNG.
#include "baselines/problem.hpp"
#include "../examples/common.hpp"
#ifdef SBMPC_HAVE_NMPC
#include "baselines/nmpc.hpp"
#endif
#ifdef SBMPC_HAVE_OMPL
#include "baselines/ompl_planners.hpp"
#endif

#include <sbmpc/io/scenario.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace sbmpc::baselines;
using sbmpc::Vec;

namespace {

[[noreturn]] void usage_error(const std::string& message) {
  std::fprintf(stderr,
               "%s\nusage: compare_sec_4_1 [--family table-4.3|table-4.4|both] [--scenarios DIR] [--count N]\n"
               "       [--methods sbmpc,mpc_sq,mpc_ga1,mpc_ga2,sst,rrt,kpiece1] [--ompl-time-limit S]\n"
               "       [--generate DIR] [--seed S] [--out DIR] [--no-plot] [--expect FAMILY.METHOD=N,...]\n",
               message.c_str());
  std::exit(2);
}

/// One column of the dissertation's Tables 4.3 / 4.4 (empty name: no such column).
struct Reference {
  const char* mean_time;
  const char* median_time;
  const char* distance;
  const char* success;
};

struct Method {
  std::string key;   ///< command-line name
  std::string name;  ///< column title
  std::function<Run(const Problem2D&, std::size_t index)> run;
  std::optional<Reference> table_4_3, table_4_4;
};

struct Options {
  std::vector<std::string> families{"table-4.3", "table-4.4"};
  std::optional<fs::path> scenarios;
  std::optional<fs::path> generate;
  int count = 100;
  std::vector<std::string> methods;
  double ompl_time_limit = 10.0;
  unsigned long seed = 2011;
  fs::path out = "sec_4_1_out";
  bool plot = true;
  sbmpc::examples::Expectations expect;  ///< --expect FAMILY.METHOD=N
};

double parse_number(const std::string& flag, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    usage_error(flag + ": expected a number, got '" + text + "'");
  }
}

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + ": missing value");
      return argv[++i];
    };
    if (a == "--family") {
      const std::string f = value();
      if (f == "both") o.families = {"table-4.3", "table-4.4"};
      else if (f == "table-4.3" || f == "table-4.4") o.families = {f};
      else usage_error("--family: expected table-4.3, table-4.4 or both, got '" + f + "'");
    } else if (a == "--scenarios") {
      o.scenarios = value();
    } else if (a == "--generate") {
      o.generate = value();
    } else if (a == "--count") {
      const double c = parse_number(a, value());
      if (c < 1 || c != std::floor(c) || c > 100000) usage_error("--count: must be a whole number >= 1");
      o.count = static_cast<int>(c);
    } else if (a == "--methods") {
      std::stringstream ss(value());
      for (std::string m; std::getline(ss, m, ',');)
        if (!m.empty()) o.methods.push_back(m);
      if (o.methods.empty()) usage_error("--methods: empty list");
    } else if (a == "--ompl-time-limit") {
      o.ompl_time_limit = parse_number(a, value());
      if (o.ompl_time_limit <= 0) usage_error("--ompl-time-limit: must be > 0");
    } else if (a == "--seed") {
      const double s = parse_number(a, value());
      if (s < 0 || s != std::floor(s)) usage_error("--seed: must be a whole number >= 0");
      o.seed = static_cast<unsigned long>(s);
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--no-plot") {
      o.plot = false;
    } else if (a == "--expect") {
      const std::string e = value();
      if (!o.expect.parse(e)) usage_error("--expect: expected FAMILY.METHOD=N[,...] (each key once), got '" + e + "'");
    } else {
      usage_error("unknown argument '" + a + "'");
    }
  }
  if (o.scenarios && o.families.size() != 1) usage_error("--scenarios: needs --family table-4.3 or table-4.4");
  if (o.scenarios && o.generate) usage_error("--scenarios and --generate: give one of them");
  return o;
}

/// Section 4.1.1 (table-4.3) / 4.1.2 (table-4.4) generator, the rules written in
/// every public file's name: 30 circles r ~ U[0.5, 1.5] m, centres U[1, 19]^2, at
/// least 1 m clear of start and goal, overlaps allowed.
void generate_family(const std::string& family, const fs::path& dir, int count, unsigned long seed) {
  fs::create_directories(dir);
  std::mt19937_64 rng(seed + (family == "table-4.4" ? 1 : 0));
  std::uniform_real_distribution<double> centre(1.0, 19.0), radius(0.5, 1.5), unit(0.0, 1.0);
  constexpr double deg = std::numbers::pi / 180.0;
  for (int k = 0; k < count; ++k) {
    Vec<3> start(0, 0, 0);
    Vec<2> goal(20, 20);
    if (family == "table-4.4") {
      start = Vec<3>(20 * unit(rng), unit(rng), (30 + 120 * unit(rng)) * deg);
      goal = Vec<2>(20 * unit(rng), 19 + unit(rng));
    }
    const sbmpc::baselines::Model model;
    sbmpc::io::TypedScenario<sbmpc::baselines::Model> t;
    char name[64];
    std::snprintf(name, sizeof name, "%s/%03d generated, seed %lu", family.c_str(), k, seed);
    t.info.name = name;
    t.problem = sbmpc::default_problem(model, start, {goal, 0.5});  // section 4.1.1 bounds
    t.settings = sbmpc::default_settings(model);                    // Table 4.2
    for (int n = 0; n < 30;) {
      const Vec<2> c(centre(rng), centre(rng));
      const double r = radius(rng);
      if ((c - start.head<2>()).norm() < r + 1.0 || (c - goal).norm() < r + 1.0) continue;
      t.info.obstacles.emplace_back(sbmpc::collision::Sphere{Eigen::Vector3d(c[0], c[1], 0.0), r});
      ++n;
    }
    char file[16];
    std::snprintf(file, sizeof file, "%03d.json", k);
    sbmpc::io::write_scenario(sbmpc::io::make_scenario(std::move(t)), dir / file);
  }
}

std::vector<fs::path> scenario_files(const fs::path& dir, int count) {
  if (!fs::is_directory(dir)) usage_error("--scenarios: not a directory: " + dir.string());
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) usage_error("--scenarios: no *.json in " + dir.string());
  if (static_cast<int>(files.size()) > count) files.resize(static_cast<std::size_t>(count));
  return files;
}

std::vector<Method> all_methods([[maybe_unused]] const Options& o) {
  std::vector<Method> m;
#ifdef SBMPC_HAVE_NMPC
  m.push_back({"mpc_sq", "MPC_SQ", [](const Problem2D& p, std::size_t) { return mpc_sq(p); },
               Reference{"3.76 s", "1.99 s", "30.24 m", "7%"}, Reference{"2.43 s", "2.24 s", "20.57 m", "9%"}});
  // The GA is seeded per scenario so every run is reproducible.
  auto ga = [seed = o.seed](GaOptions (*options)()) {
    return [seed, options](const Problem2D& p, std::size_t i) {
      GaOptions g = options();
      g.seed = seed * 1000003ULL + i;
      return mpc_ga(p, g);
    };
  };
  m.push_back({"mpc_ga1", "MPC_GA1", ga(mpc_ga1_options), Reference{"1.89 s", "1.69 s", "33.04 m", "73%"},
               Reference{"3.85 s", "3.42 s", "23.24 m", "90%"}});
  m.push_back({"mpc_ga2", "MPC_GA2", ga(mpc_ga2_options), Reference{"4.64 s", "4.21 s", "38.95 m", "74%"},
               Reference{"6.91 s", "4.77 s", "25.09 m", "81%"}});
#endif
  m.push_back({"sbmpc", "SBMPC", nullptr, Reference{"1.59 s", "0.11 s", "30.62 m", "100%"},
               Reference{"1.02 s", "0.018 s", "22.20 m", "99%"}});
#ifdef SBMPC_HAVE_OMPL
  for (const auto planner : {OmplPlanner::sst, OmplPlanner::rrt, OmplPlanner::kpiece1}) {
    const std::string key = planner == OmplPlanner::sst ? "sst" : planner == OmplPlanner::rrt ? "rrt" : "kpiece1";
    m.push_back({key, std::string(to_string(planner)),
                 [planner, limit = o.ompl_time_limit](const Problem2D& p, std::size_t) {
                   OmplOptions opt;
                   opt.time_limit_s = limit;
                   return ompl_plan(p, planner, opt);
                 },
                 std::nullopt, std::nullopt});
  }
#endif
  if (o.methods.empty()) return m;
  std::vector<Method> chosen;
  for (const auto& key : o.methods) {
    auto it = std::find_if(m.begin(), m.end(), [&](const Method& x) { return x.key == key; });
    if (it == m.end()) {
      std::string known;
      for (const auto& x : m) known += (known.empty() ? "" : ", ") + x.key;
      usage_error("--methods: unknown or not built: '" + key + "' (this build: " + known + ")");
    }
    chosen.push_back(*it);
  }
  if (std::none_of(chosen.begin(), chosen.end(), [](const Method& x) { return x.key == "sbmpc"; }))
    chosen.insert(chosen.begin(), *std::find_if(m.begin(), m.end(), [](const Method& x) { return x.key == "sbmpc"; }));
  return chosen;
}

struct Row {
  std::string file;
  std::vector<Circle> circles;
  Vec<3> start;
  Vec<2> goal;
  int horizon = 0;
  bool horizon_from_sbmpc = true;
  std::vector<Run> runs;  ///< one per method, in method order
};

std::string fmt_time(double s) {
  char b[32];
  if (s < 1e-3) std::snprintf(b, sizeof b, "%.0f us", s * 1e6);
  else if (s < 1.0) std::snprintf(b, sizeof b, "%.2f ms", s * 1e3);
  else std::snprintf(b, sizeof b, "%.2f s", s);
  return b;
}

struct Summary {
  double mean_first = 0, median_first = 0, mean_total = 0, median_total = 0, mean_distance = 0, success = 0;
  double paired_sbmpc_distance = 0;  ///< SBMPC's mean distance on the scenarios this method solved (both solved)
  double paired_distance = 0;        ///< this method's mean distance on the same scenarios
  int paired = 0;
};

Summary summarize(const std::vector<Row>& rows, std::size_t m, std::size_t sbmpc) {
  std::vector<double> first, total, dist, pd, ps;
  int ok = 0;
  for (const auto& r : rows) {
    const Run& x = r.runs[m];
    first.push_back(x.first_update_s);
    total.push_back(x.total_s);
    if (x.success) {
      ++ok;
      dist.push_back(x.distance);
      if (r.runs[sbmpc].success) {
        pd.push_back(x.distance);
        ps.push_back(r.runs[sbmpc].distance);
      }
    }
  }
  Summary s;
  s.mean_first = mean(first);
  s.median_first = median(first);
  s.mean_total = mean(total);
  s.median_total = median(total);
  s.mean_distance = mean(dist);
  s.success = rows.empty() ? 0 : 100.0 * ok / static_cast<double>(rows.size());
  s.paired_distance = mean(pd);
  s.paired_sbmpc_distance = mean(ps);
  s.paired = static_cast<int>(pd.size());
  return s;
}

std::string table(const std::string& family, const std::vector<Method>& methods, const std::vector<Row>& rows,
                  const std::string& source) {
  const std::size_t sb = static_cast<std::size_t>(
      std::find_if(methods.begin(), methods.end(), [](const Method& m) { return m.key == "sbmpc"; }) -
      methods.begin());
  std::vector<Summary> s;
  for (std::size_t m = 0; m < methods.size(); ++m) s.push_back(summarize(rows, m, sb));
  std::ostringstream o;
  char b[160];
  const bool t43 = family == "table-4.3";
  o << "### " << (t43 ? "Table 4.3 (section 4.1.1, fixed start and goal)" : "Table 4.4 (section 4.1.2, random start and goal)")
    << ": " << rows.size() << " scenarios from " << source << "\n\n";
  auto header = [&] {
    o << "| |";
    for (const auto& m : methods) o << " " << m.name << " |";
    o << "\n|---|";
    for (std::size_t i = 0; i < methods.size(); ++i) o << "---:|";
    o << "\n";
  };
  header();
  auto line = [&](const char* label, auto cell) {
    o << "| " << label << " |";
    for (std::size_t m = 0; m < methods.size(); ++m) o << " " << cell(m) << " |";
    o << "\n";
  };
  line("mean first-update CPU time", [&](std::size_t m) { return fmt_time(s[m].mean_first); });
  line("median first-update CPU time", [&](std::size_t m) { return fmt_time(s[m].median_first); });
  line("median time / SBMPC median", [&](std::size_t m) {
    std::snprintf(b, sizeof b, "%.3g", s[sb].median_first > 0 ? s[m].median_first / s[sb].median_first : 0.0);
    return std::string(b);
  });
  line("mean distance (successes)", [&](std::size_t m) {
    std::snprintf(b, sizeof b, "%.2f m", s[m].mean_distance);
    return std::string(b);
  });
  line("success rate", [&](std::size_t m) {
    std::snprintf(b, sizeof b, "%.0f%%", s[m].success);
    return std::string(b);
  });
  line("distance, both solved: this / SBMPC", [&](std::size_t m) {
    if (s[m].paired == 0) return std::string("-");
    std::snprintf(b, sizeof b, "%.2f / %.2f m (%d)", s[m].paired_distance, s[m].paired_sbmpc_distance, s[m].paired);
    return std::string(b);
  });
  line("median total CPU time (all updates)", [&](std::size_t m) { return fmt_time(s[m].median_total); });
  line("mean total CPU time (all updates)", [&](std::size_t m) { return fmt_time(s[m].mean_total); });
  o << "\nThe dissertation (MATLAB / its SBMPC code, 2.93 GHz Core 2 Duo):\n\n";
  header();
  auto ref = [&](std::size_t m) { return t43 ? methods[m].table_4_3 : methods[m].table_4_4; };
  line("mean first-update CPU time", [&](std::size_t m) { return std::string(ref(m) ? ref(m)->mean_time : "-"); });
  line("median first-update CPU time", [&](std::size_t m) { return std::string(ref(m) ? ref(m)->median_time : "-"); });
  line("mean distance (successes)", [&](std::size_t m) { return std::string(ref(m) ? ref(m)->distance : "-"); });
  line("success rate", [&](std::size_t m) { return std::string(ref(m) ? ref(m)->success : "-"); });
  int fallback = 0;
  for (const auto& r : rows) fallback += r.horizon_from_sbmpc ? 0 : 1;
  o << "\nNMPC horizon N = SBMPC's N* (Table 4.2)";
  if (fallback) o << "; " << fallback << " scenario(s) without an SBMPC plan used N = ceil(1.5 d / u_max)";
  o << ". First update: SBMPC and OMPL plan the whole path in it; NMPC optimizes the first control.\n";
  return o.str();
}

void write_results(const fs::path& path, const std::string& family, const std::vector<Method>& methods,
                   const std::vector<Row>& rows) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f.precision(10);
    f << "{\"family\": \"" << family << "\", \"methods\": [";
    for (std::size_t m = 0; m < methods.size(); ++m) f << (m ? ", " : "") << "\"" << methods[m].name << "\"";
    f << "], \"scenarios\": [\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      f << (i ? ",\n" : "") << "{\"file\": \"" << r.file << "\", \"horizon\": " << r.horizon
        << ", \"horizon_from_sbmpc\": " << (r.horizon_from_sbmpc ? "true" : "false") << ", \"runs\": [";
      for (std::size_t m = 0; m < r.runs.size(); ++m) {
        const Run& x = r.runs[m];
        f << (m ? ", " : "") << "{\"method\": \"" << methods[m].name << "\", \"success\": " << (x.success ? "true" : "false")
          << ", \"outcome\": \"" << x.outcome << "\", \"first_update_s\": " << x.first_update_s
          << ", \"total_s\": " << x.total_s << ", \"updates\": " << x.updates << ", \"distance\": " << x.distance << "}";
      }
      f << "]}";
    }
    f << "\n]}\n";
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

/// Figs 4.1-4.3 analogues: a scenario where MPC_SQ fails but SBMPC succeeds, the
/// one SBMPC solves where the most other methods fail, and one where SBMPC fails.
void plot(const fs::path& out, const std::string& family, const std::vector<Method>& methods,
          const std::vector<Row>& rows) {
  auto idx = [&](const char* key) -> std::optional<std::size_t> {
    for (std::size_t m = 0; m < methods.size(); ++m)
      if (methods[m].key == key) return m;
    return std::nullopt;
  };
  const std::size_t sb = *idx("sbmpc");
  const auto sq = idx("mpc_sq");
  std::vector<std::pair<std::size_t, std::string>> picks;
  auto pick = [&](auto pred, const std::string& label) {
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (pred(rows[i]) && std::none_of(picks.begin(), picks.end(), [&](const auto& p) { return p.first == i; })) {
        picks.emplace_back(i, label);
        return;
      }
  };
  if (sq) pick([&](const Row& r) { return r.runs[sb].success && !r.runs[*sq].success; }, "MPC_SQ fails (cf. Fig 4.1)");
  // The scenario SBMPC solves where the most other methods fail.
  auto failures = [&](const Row& r) {
    int n = 0;
    for (std::size_t m = 0; m < methods.size(); ++m) n += m != sb && !r.runs[m].success ? 1 : 0;
    return n;
  };
  int most = 0;
  for (const auto& r : rows)
    if (r.runs[sb].success) most = std::max(most, failures(r));
  if (most > 0)
    pick([&](const Row& r) { return r.runs[sb].success && failures(r) == most; },
         std::to_string(most) + " of " + std::to_string(methods.size() - 1) + " other methods fail (cf. Fig 4.2)");
  pick([&](const Row& r) { return !r.runs[sb].success; }, "SBMPC fails (cf. Fig 4.3)");
  if (picks.empty() && !rows.empty()) picks.emplace_back(0, "first scenario");
  const fs::path data = out / (family + "_paths.json");
  {
    std::ofstream f(data);
    f << "{\"title\": \"" << family << ": every method's executed path\", \"methods\": [";
    for (std::size_t m = 0; m < methods.size(); ++m) f << (m ? ", " : "") << "\"" << methods[m].name << "\"";
    f << "], \"cases\": [";
    for (std::size_t c = 0; c < picks.size(); ++c) {
      const Row& r = rows[picks[c].first];
      f << (c ? "," : "") << "\n{\"label\": \"" << fs::path(r.file).stem().string() << ": " << picks[c].second
        << "\", \"goal\": [" << r.goal[0] << "," << r.goal[1] << ",0.5], \"circles\": [";
      for (std::size_t j = 0; j < r.circles.size(); ++j)
        f << (j ? "," : "") << "[" << r.circles[j].center[0] << "," << r.circles[j].center[1] << ","
          << r.circles[j].radius << "]";
      f << "], \"paths\": [";
      for (std::size_t m = 0; m < r.runs.size(); ++m) {
        f << (m ? "," : "") << "{\"success\": " << (r.runs[m].success ? "true" : "false") << ", \"xy\": [";
        for (std::size_t k = 0; k < r.runs[m].path.size(); ++k)
          f << (k ? "," : "") << "[" << r.runs[m].path[k][0] << "," << r.runs[m].path[k][1] << "]";
        f << "]}";
      }
      f << "]}";
    }
    f << "]}\n";
  }
  const fs::path png = out / (family + "_paths.png");
  const std::string cmd = "/usr/bin/python3 \"" SBMPC_SOURCE_DIR "/benchmarks/plot_compare.py\" \"" + data.string() +
                          "\" \"" + png.string() + "\"";
  if (std::system(cmd.c_str()) == 0) std::printf("plot: %s\n", png.c_str());
  else std::fprintf(stderr, "plot failed (needs /usr/bin/python3 with matplotlib); data in %s\n", data.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Options o = parse_args(argc, argv);
  std::vector<Method> methods = all_methods(o);
#ifdef SBMPC_HAVE_OMPL
  ompl_seed(o.seed);
#endif
  try {
    fs::create_directories(o.out);
  } catch (const std::exception& e) {
    usage_error(std::string("--out: ") + e.what());
  }
  const std::size_t sb = static_cast<std::size_t>(
      std::find_if(methods.begin(), methods.end(), [](const Method& m) { return m.key == "sbmpc"; }) - methods.begin());
  SbmpcRunner sbmpc_runner;  // one SBMPC planner for every scenario
  std::printf("Section 4.1 comparison; methods:");
  for (const auto& m : methods) std::printf(" %s", m.name.c_str());
  std::printf("\n");
  for (const auto& family : o.families) {
    fs::path dir = o.scenarios ? *o.scenarios : fs::path(SBMPC_DATA_DIR) / "scenarios" / family;
    if (o.generate) {
      dir = *o.generate / family;
      generate_family(family, dir, o.count, o.seed);
      std::printf("wrote %d %s scenario files to %s\n", o.count, family.c_str(), dir.c_str());
    }
    const auto files = scenario_files(dir, o.count);
    std::vector<Row> rows;
    for (std::size_t i = 0; i < files.size(); ++i) {
      std::optional<sbmpc::io::Scenario> s;
      Problem2D p;
      try {
        s.emplace(sbmpc::io::load_scenario(files[i]));
        p = make_problem(*s, 0);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", files[i].c_str(), e.what());
        return 2;
      }
      Row row;
      row.file = files[i].string();
      row.runs.resize(methods.size());
      const SbmpcRun sbmpc = sbmpc_runner.run(*s);
      row.runs[sb] = sbmpc.run;
      row.horizon = sbmpc.horizon;
      if (row.horizon == 0) {  // no SBMPC plan: a generous horizon for the NMPC
        row.horizon_from_sbmpc = false;
        row.horizon = static_cast<int>(
            std::ceil(1.5 * (p.goal - p.start.head<2>()).norm() / (p.input_bounds.max[0] * p.control_period)));
      }
      p.horizon = row.horizon;
      row.circles = p.circles;
      row.start = p.start;
      row.goal = p.goal;
      for (std::size_t m = 0; m < methods.size(); ++m)
        if (m != sb) row.runs[m] = methods[m].run(p, i);
      rows.push_back(std::move(row));
      std::fprintf(stderr, "\r  %s: %zu/%zu scenarios", family.c_str(), i + 1, files.size());
    }
    std::fprintf(stderr, "\n");
    const std::string t = table(family, methods, rows, dir.string());
    std::printf("\n%s\n", t.c_str());
    {
      std::ofstream f(o.out / (family + "_table.md"));
      f << t;
    }
    write_results(o.out / (family + "_results.json"), family, methods, rows);
    for (std::size_t m = 0; m < methods.size(); ++m)
      o.expect.check(family + "." + methods[m].key,
                     std::count_if(rows.begin(), rows.end(), [m](const Row& r) { return r.runs[m].success; }));
    if (o.plot) plot(o.out, family, methods, rows);
  }
  std::printf("machine: this one, one thread per method, CPU time (CLOCK_THREAD_CPUTIME_ID)\n");
  return o.expect.finish();
}
