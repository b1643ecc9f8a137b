// Scale report for issue 11 (hardening): wall-clock time of parsing a
// scenario (JSON, typed values, World build, validation) and of planning it,
// and the peak resident memory (each case in a process of its own), as the obstacle count grows:
// spheres (a sonar-like cloud, 3-D; a 2-D field) and one polygon with many
// vertices. Timing lives here, not in the tests (tests/test_hardening.cpp
// asserts the outcomes).
//
//   ./build/release/benchmarks/scale_report            # 25k .. 200k spheres, 5k .. 50k vertices
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

namespace {

namespace io = sbmpc::io;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

long peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

const char* head2d = R"({"format":"sbmpc-scenario/1","name":"scale","model":"kinematic2d","start":{"state":[0,0,0]},)"
                     R"("goal":{"position":[20,20],"radius":0.5},"obstacles":[)";
const char* head3d = R"({"format":"sbmpc-scenario/1","name":"scale","model":"kinematic3d",)"
                     R"("start":{"state":[0,0,-10,0,0,0]},"goal":{"position":[20,20,-10],"radius":0.5},)"
                     R"("state_bounds":{"min":[-5,-5,-20,-3.2,-1.5,-7],"max":[30,30,0,3.2,1.5,7]},"obstacles":[)";

std::string spheres(std::size_t n, bool three_d) {
  std::mt19937 rng(2011);
  std::uniform_real_distribution<double> xy(-5.0, 30.0), jitter(-0.3, 0.3);
  std::ostringstream o;
  o.precision(6);
  o << (three_d ? head3d : head2d);
  for (std::size_t i = 0; i < n;) {
    const double x = xy(rng), y = xy(rng);
    if (std::hypot(x, y) < 0.5 || std::hypot(x - 20, y - 20) < 1.0) continue;
    o << (i++ ? "," : "") << R"({"type":"sphere","center":[)" << x << ',' << y;
    if (three_d) o << ',' << -15.0 + 2.0 * std::sin(x / 5.0) * std::cos(y / 4.0) + jitter(rng) << R"(],"radius":0.05})";
    else o << R"(],"radius":0.0005})";
  }
  o << "]}";
  return o.str();
}

std::string polygon(std::size_t n, bool three_d) {
  std::ostringstream o;
  o.precision(10);
  o << (three_d ? head3d : head2d) << R"({"type":"polygon","vertices":[)";
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    const double r = 3.0 + 0.5 * std::sin(40.0 * t);
    o << (k ? "," : "") << '[' << 10.0 + r * std::cos(t) << ',' << 10.0 + r * std::sin(t) << ']';
  }
  o << "]" << (three_d ? R"(,"z_range":[-20,-5])" : "") << "}]}";
  return o.str();
}

/// One row, measured in a child process of its own (so the peak RSS is this case's).
template <class Make>
void row(const char* what, std::size_t n, Make make) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid != 0) {
    int status = 0;
    waitpid(pid, &status, 0);
    return;
  }
  const std::string text = make();
  const auto t0 = std::chrono::steady_clock::now();
  const io::Scenario s = io::parse_scenario(text);
  const double load = seconds_since(t0);
  const io::Result r = io::plan_scenario(s);
  std::printf("| %-22s | %8zu | %6.1f MB | %7.3f s | %7.3f s | %-13s | %6zu | %5ld MB |\n", what, n,
              static_cast<double>(text.size()) / 1e6, load, r.planning_time_s, std::string(io::to_string(r.status)).c_str(),
              r.expansions, peak_rss_mb());
  std::fflush(stdout);
  _exit(0);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  std::printf("| case | count | file | load (parse + world + validation) | plan | status | expansions | peak RSS |\n");
  std::printf("|---|---:|---:|---:|---:|---|---:|---:|\n");
  for (const std::size_t n : {25000u, 50000u, 100000u, 200000u}) {
    if (quick && n > 25000u) break;
    row("spheres, 3-D cloud", n, [n] { return spheres(n, true); });
  }
  for (const std::size_t n : {25000u, 50000u, 100000u, 200000u}) {
    if (quick && n > 25000u) break;
    row("circles, 2-D field", n, [n] { return spheres(n, false); });
  }
  for (const std::size_t n : {5000u, 50000u}) {
    if (quick && n > 5000u) break;
    row("polygon vertices, 2-D", n, [n] { return polygon(n, false); });
  }
  for (const std::size_t n : {5000u, 50000u}) {
    if (quick && n > 5000u) break;
    row("polygon vertices, 3-D", n, [n] { return polygon(n, true); });
  }
  return 0;
}
