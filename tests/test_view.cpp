// The viewer's page generation (sbmpc/io/view.hpp): the scene document embedded in
// the page holds the scenario's and the overlays' numbers (each compared with the
// files read independently, with nlohmann::json), bad overlays are rejected
// naming the overlay and the field, and the page is written atomically.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sbmpc/io/closed_loop.hpp>
#include <sbmpc/io/result.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/io/view.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace io = sbmpc::io;
using json = nlohmann::json;
using Catch::Contains;
using Catch::StartsWith;

const fs::path data = SBMPC_DATA_DIR;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  REQUIRE(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The scene document of a page, read back from its <script type="application/json"> element.
json scene_of(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"sbmpc-scene\">";
  const auto a = html.find(open);
  REQUIRE(a != std::string::npos);
  const auto b = html.find("</script>", a);
  REQUIRE(b != std::string::npos);
  return json::parse(html.substr(a + open.size(), b - a - open.size()));
}

/// Three numbers of a JSON array, or of its first two and z = 0.
std::vector<double> pos3(const json& a, std::size_t at = 0, std::size_t n = 3) {
  std::vector<double> v;
  for (std::size_t i = 0; i < 3; ++i) v.push_back(i < n ? a.at(at + i).get<double>() : 0.0);
  return v;
}

std::vector<double> as_vec(const json& a) { return a.get<std::vector<double>>(); }

/// The one shared plan of sec-4.2.4/000 (3-D) as a result document.
const std::string& planned_3d() {
  static const std::string doc =
      io::result_to_json(io::plan_scenario(io::load_scenario(data / "scenarios/sec-4.2.4/000.json")));
  return doc;
}

/// The one shared closed-loop run of loop-2d/000 (hidden and moving obstacles).
const std::string& run_2d() {
  static const std::string doc = io::run_scenario(io::load_scenario(data / "scenarios/loop-2d/000.json")).json;
  return doc;
}

}  // namespace

TEST_CASE("view: the scene holds a 3-D scenario's start, goal, bounds and obstacles", "[view]") {
  const fs::path file = data / "scenarios/sec-4.2.4/000.json";
  const json f = json::parse(read_file(file));
  const std::string html = io::view_html(io::load_scenario(file), {});
  const json s = scene_of(html);
  CHECK(s["model"] == "kinematic3d");
  CHECK(s["dimension"] == 3);
  CHECK(s["scenario"] == f["name"]);
  REQUIRE(s["obstacles"].size() == f["obstacles"].size());
  REQUIRE(f["obstacles"].size() == 40);
  for (std::size_t i = 0; i < f["obstacles"].size(); ++i) {
    CHECK(s["obstacles"][i]["type"] == "sphere");
    CHECK(as_vec(s["obstacles"][i]["center"]) == as_vec(f["obstacles"][i]["center"]));
    CHECK(s["obstacles"][i]["radius"].get<double>() == f["obstacles"][i]["radius"].get<double>());
    CHECK(s["obstacles"][i]["hidden"] == false);
  }
  // kinematic3d: position state[0..2], attitude (phi, theta, psi) state[3..5].
  CHECK(as_vec(s["start"]["position"]) == pos3(f["start"]["state"], 0));
  CHECK(as_vec(s["start"]["attitude"]) == pos3(f["start"]["state"], 3));
  CHECK(as_vec(s["goal"]["center"]) == as_vec(f["goal"]["position"]));
  CHECK(s["goal"]["radius"].get<double>() == f["goal"]["radius"].get<double>());
  CHECK(as_vec(s["bounds"]["min"]) == pos3(f["state_bounds"]["min"], 0));
  CHECK(as_vec(s["bounds"]["max"]) == pos3(f["state_bounds"]["max"], 0));
  CHECK(s["overlays"].empty());
  // Self-contained: three.js r111 and OrbitControls inlined, no external script or network reference.
  CHECK_THAT(html, Contains("THREE.OrbitControls"));
  CHECK_THAT(html, Contains("REVISION=\"111\""));
  CHECK(html.find("<script src") == std::string::npos);
  CHECK(html.find("<link") == std::string::npos);
  CHECK(html.size() > 850000);
}

TEST_CASE("view: the NPS AUV II state layout (position 6..8, attitude 9..11) and heightmaps", "[view]") {
  const fs::path nps = data / "scenarios/sec-4.3.1-decoupled/000.json";
  const json f = json::parse(read_file(nps));
  const json s = scene_of(io::view_html(io::load_scenario(nps), {}));
  CHECK(s["model"] == "nps_auv2_decoupled");
  CHECK(as_vec(s["start"]["position"]) == pos3(f["start"]["state"], 6));
  CHECK(as_vec(s["start"]["attitude"]) == pos3(f["start"]["state"], 9));
  CHECK_THAT(s["z_label"].get<std::string>(), Contains("NED"));

  const fs::path terrain = data / "scenarios/terrain/steep_hill_terrain.json";
  const json t = json::parse(read_file(terrain));
  const json st = scene_of(io::view_html(io::load_scenario(terrain), {}));
  std::size_t k = 0;
  while (k < t["obstacles"].size() && t["obstacles"][k]["type"] != "heightmap") ++k;
  REQUIRE(k < t["obstacles"].size());
  const json& h = st["obstacles"][k];
  const json& depths = t["obstacles"][k]["depths"];
  CHECK(h["type"] == "heightmap");
  REQUIRE(h["rows"] == depths.size());
  REQUIRE(h["cols"] == depths[0].size());
  REQUIRE(depths.size() <= 513);  // drawn at full resolution
  CHECK(h["z"] == depths);
  const double x0 = t["obstacles"][k]["origin"][0], cell = t["obstacles"][k]["cell"];
  CHECK(h["x"][1].get<double>() == x0 + cell);
}

TEST_CASE("view: a result's path is the result's trajectory", "[view]") {
  const fs::path file = data / "scenarios/sec-4.2.4/000.json";
  const std::string& doc = planned_3d();
  const json r = json::parse(doc);
  REQUIRE(r["status"] == "success");
  const json s = scene_of(io::view_html(io::load_scenario(file), {{"SBMPC", doc}, {"again", doc}}));
  REQUIRE(s["overlays"].size() == 2);
  const json& o = s["overlays"][0];
  CHECK(o["label"] == "SBMPC");
  CHECK(o["kind"] == "result");
  CHECK(o["status"] == "success");
  CHECK(o["cost"].get<double>() == r["cost"].get<double>());
  CHECK(o["path_length"].get<double>() == r["path_length"].get<double>());
  CHECK(o["planning_time_s"].get<double>() == r["planning_time_s"].get<double>());
  const json& tr = r["trajectory"];
  REQUIRE(o["position"].size() == tr.size());
  REQUIRE(o["t"].size() == tr.size());
  CHECK(as_vec(o["position"].front()) == pos3(tr.front()["state"], 0));
  CHECK(as_vec(o["position"].back()) == pos3(tr.back()["state"], 0));
  CHECK(as_vec(o["attitude"].back()) == pos3(tr.back()["state"], 3));
  CHECK(o["t"].back().get<double>() == tr.back()["t"].get<double>());
}

TEST_CASE("view: a closed-loop run's horizons, reveals and moving obstacles", "[view]") {
  const fs::path file = data / "scenarios/loop-2d/000.json";
  const json f = json::parse(read_file(file));
  const json run = json::parse(run_2d());
  const json s = scene_of(io::view_html(io::load_scenario(file), {{"closed loop", run_2d()}}));
  CHECK(s["dimension"] == 2);
  REQUIRE(s["overlays"].size() == 1);
  const json& o = s["overlays"][0];
  CHECK(o["kind"] == "run");
  CHECK(o["status"] == run["status"]);
  CHECK(o["plant"] == run["plant"]);
  CHECK(o["path_length"].get<double>() == run["path_length"].get<double>());
  REQUIRE(o["replans"].size() == run["replans"].size());
  REQUIRE(run["replans"].size() > 3);
  std::size_t with_horizon = 0;
  double planning = 0.0;
  for (std::size_t i = 0; i < run["replans"].size(); ++i) {
    const json& rp = run["replans"][i];
    planning += rp["planning_time_s"].get<double>();
    CHECK(o["replans"][i]["t"].get<double>() == rp["t"].get<double>());
    if (!rp.contains("horizon")) {
      CHECK(o["replans"][i]["horizon"].empty());
      continue;
    }
    ++with_horizon;
    REQUIRE(o["replans"][i]["horizon"].size() == rp["horizon"].size());
    CHECK(as_vec(o["replans"][i]["horizon"].front()) == pos3(rp["horizon"].front(), 0, 2));
  }
  CHECK(with_horizon > 3);
  CHECK(o["planning_time_s"].get<double>() == Approx(planning));
  // The executed path: the plant's trajectory, 2-D positions at z = 0, heading psi = state[2].
  const json& tr = run["trajectory"];
  REQUIRE(o["position"].size() == tr.size());
  CHECK(as_vec(o["position"].front()) == pos3(tr.front()["state"], 0, 2));
  CHECK(as_vec(o["position"].back()) == pos3(tr.back()["state"], 0, 2));
  CHECK(as_vec(o["attitude"].back()) == std::vector<double>{0.0, 0.0, tr.back()["state"][2].get<double>()});
  REQUIRE(o["revealed"] == run["revealed"]);
  REQUIRE(!run["revealed"].empty());
  // Hidden and moving obstacles as the scenario says.
  REQUIRE(s["obstacles"].size() == f["obstacles"].size());
  int moving = 0, hidden = 0;
  for (std::size_t i = 0; i < f["obstacles"].size(); ++i) {
    const json& fo = f["obstacles"][i];
    CHECK(s["obstacles"][i]["hidden"] == fo.value("hidden", false));
    hidden += fo.value("hidden", false) ? 1 : 0;
    const std::vector<double> v = fo.contains("velocity") ? pos3(fo["velocity"], 0, 2) : std::vector<double>(3, 0.0);
    CHECK(as_vec(s["obstacles"][i]["velocity"]) == v);
    moving += fo.contains("velocity") ? 1 : 0;
    CHECK(as_vec(s["obstacles"][i]["center"]) == pos3(fo["center"], 0, 2));
  }
  CHECK(moving > 0);
  CHECK(hidden > 0);
  CHECK(s["sensing_range"].get<double>() == f["sensing"]["range"].get<double>());
}

TEST_CASE("view: bad overlays are rejected naming the overlay and the field", "[view]") {
  const io::Scenario s3 = io::load_scenario(data / "scenarios/sec-4.2.4/000.json");
  const io::Scenario s2 = io::load_scenario(data / "scenarios/loop-2d/000.json");
  const json result = json::parse(planned_3d());
  const json run = json::parse(run_2d());
  auto rejects = [](const io::Scenario& s, const std::string& label, const std::string& doc) {
    try {
      (void)io::view_html(s, {{label, doc}});
    } catch (const io::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK_THAT(rejects(s3, "bad.json", "{not json"), StartsWith("bad.json: invalid JSON"));
  CHECK_THAT(rejects(s3, "arr.json", "[1, 2]"), StartsWith("arr.json: expected an object"));
  CHECK_THAT(rejects(s3, "s.json", read_file(data / "scenarios/sec-4.2.4/000.json")),
             StartsWith("s.json: format: expected \"sbmpc-result/1\" or \"sbmpc-run/1\", got 'sbmpc-scenario/1'"));
  {
    json r = result;
    r.erase("trajectory");
    CHECK_THAT(rejects(s3, "r", r.dump()), StartsWith("r: trajectory: required field missing"));
  }
  {
    json r = result;
    r["trajectory"][1]["state"].erase(0);
    CHECK_THAT(rejects(s3, "r", r.dump()), StartsWith("r: trajectory[1].state: expected an array of 6 numbers"));
  }
  {
    json r = result;
    r["status"] = "great";
    CHECK_THAT(rejects(s3, "r", r.dump()), StartsWith("r: status: unknown status"));
  }
  // A result or run of another model than the scenario's.
  CHECK_THAT(rejects(s2, "sbmpc-3d.json", result.dump()),
             StartsWith("sbmpc-3d.json: model: the result is for model 'kinematic3d', the scenario's model is "
                        "'kinematic2d'"));
  CHECK_THAT(rejects(s3, "run.json", run.dump()),
             StartsWith("run.json: model: the run is for model 'kinematic2d', the scenario's model is 'kinematic3d'"));
  CHECK(rejects(s2, "run", run.dump()) == "accepted");
  {
    json r = run;
    r.erase("replans");
    CHECK_THAT(rejects(s2, "run", r.dump()), StartsWith("run: replans: required field missing"));
  }
  {
    json r = run;
    r["trajectory"][2]["state"].push_back(1.0);
    CHECK_THAT(rejects(s2, "run", r.dump()), StartsWith("run: trajectory[2].state: expected an array of 3 numbers"));
  }
  {
    json r = run;
    r["trajectory"][2]["t"] = -1.0;
    CHECK_THAT(rejects(s2, "run", r.dump()), StartsWith("run: trajectory[2].t: times must not decrease"));
  }
  {
    json r = run;
    r["replans"][0]["horizon"][1] = json::array({1.0, 2.0, 3.0});
    CHECK_THAT(rejects(s2, "run", r.dump()), StartsWith("run: replans[0].horizon[1]: expected an array of 2 numbers"));
  }
  {
    json r = run;
    r["replans"][1].erase("t");
    CHECK_THAT(rejects(s2, "run", r.dump()), StartsWith("run: replans[1].t: required field missing"));
  }
  {
    json r = run;
    r["revealed"][0]["obstacle"] = 999;
    CHECK_THAT(rejects(s2, "run", r.dump()), StartsWith("run: revealed[0].obstacle: must be <= "));
  }
  {
    json r = run;
    r["status"] = 3;
    CHECK_THAT(rejects(s2, "run", r.dump()), StartsWith("run: status: expected a string"));
  }
  // A missing file names the overlay.
  CHECK_THROWS_WITH(io::read_overlay(data / "no-such-result.json", "missing.json"),
                    StartsWith("missing.json: cannot open file"));
}

TEST_CASE("view: text from the files cannot break out of the page's script", "[view]") {
  json f = json::parse(read_file(data / "scenarios/loop-2d/000.json"));
  f["name"] = "a </script><b>bold</b> <!-- name";
  const std::string html = io::view_html(io::parse_scenario(f.dump()), {});
  CHECK(html.find("</script><b>") == std::string::npos);
  CHECK(html.find("<!-- name") == std::string::npos);
  CHECK_THAT(html, Contains("<title>sbmpc view: a &lt;/script&gt;&lt;b&gt;bold&lt;/b&gt; &lt;!-- name</title>"));
  CHECK(scene_of(html)["scenario"] == f["name"]);  // and it reads back unchanged
}

TEST_CASE("view: write_view is atomic and writes nothing for a bad overlay", "[view]") {
  const io::Scenario s = io::load_scenario(data / "scenarios/loop-2d/000.json");
  const fs::path dir = fs::temp_directory_path() / ("sbmpc-view-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "view.html";
  io::write_view(s, {{"run", run_2d()}}, out);
  CHECK(read_file(out) == io::view_html(s, {{"run", run_2d()}}));
  // A bad overlay: nothing written, the old page stays.
  const fs::path out2 = dir / "bad.html";
  CHECK_THROWS_AS(io::write_view(s, {{"r", "{}"}}, out2), io::ScenarioError);
  CHECK_FALSE(fs::exists(out2));
  // An unwritable place: std::runtime_error naming it, no file, no temporary left behind.
  const fs::path nowhere = dir / "no" / "such" / "dir" / "view.html";
  CHECK_THROWS_WITH(io::write_view(s, {}, nowhere), Contains(nowhere.string()));
  CHECK_FALSE(fs::exists(nowhere));
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  CHECK(entries == 1);  // view.html only
  fs::remove_all(dir);
}

TEST_CASE("view: 2-D boxes and polygons in world coordinates (z = 0, infinite prisms)", "[view]") {
  json f = json::parse(read_file(data / "cli/open_water.json"));
  f["obstacles"].push_back(json::parse(R"({"type": "polygon", "vertices": [[10, 2], [14, 2], [14, 6], [12, 4], [10, 6]]})"));
  const json s = scene_of(io::view_html(io::parse_scenario(f.dump()), {}));
  REQUIRE(s["obstacles"].size() == f["obstacles"].size());
  for (std::size_t i = 0; i < f["obstacles"].size(); ++i) {
    const json& fo = f["obstacles"][i];
    const json& so = s["obstacles"][i];
    CHECK(so["type"] == fo["type"]);
    if (fo["type"] == "box") {
      CHECK(as_vec(so["center"]) == pos3(fo["center"], 0, 2));
      CHECK(as_vec(so["size"]) == pos3(fo["size"], 0, 2));
      CHECK(so["yaw"].get<double>() == fo.value("yaw", 0.0));
    } else if (fo["type"] == "polygon") {
      CHECK(so["vertices"] == fo["vertices"]);
      CHECK(so["z_range"] == json::array({nullptr, nullptr}));  // infinite in 2-D
    }
    CHECK(so["velocity"] == json::array({0.0, 0.0, 0.0}));
  }
  CHECK(s["start"]["attitude"][2].get<double>() == f["start"]["state"][2].get<double>());  // kinematic2d: psi = state[2]
}
