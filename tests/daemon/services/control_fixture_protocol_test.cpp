// The fixture requests of the control protocol (fixture-axis, fixture-region, fixture-clear,
// fixture-list): each hostile or wrong line refused with its own message and only a
// ControlProtocolError; accepted lines give the FixtureChange the loop gets; the workspace check;
// and the fixtures / haptics members of the status reply.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "teleop/daemon/services/control_protocol.hpp"

namespace teleop::daemon {
namespace {

using nlohmann::json;

struct Refused {
  std::string line;
  const char* message;  // expected substring of the error
};

std::string axis(const std::string& rest) {
  return R"({"cmd":"fixture-axis",)" + rest + "}";
}
std::string region(const std::string& rest) {
  return R"({"cmd":"fixture-region",)" + rest + "}";
}
const std::string kPoints = R"("entry_m":[0.5,0,0.3],"target_m":[0.5,0,0.2])";

const std::vector<Refused>& refused_cases() {
  static const std::vector<Refused> kCases = {
      // fixture-axis
      {R"({"cmd":"fixture-axis"})", "missing \"mode\": off, guide or constrain"},
      {axis(R"("mode":"insert")"), "unknown mode \"insert\"; allowed: off, guide, constrain"},
      {axis(R"("mode":"CONSTRAIN")"), "unknown mode \"CONSTRAIN\""},
      {axis(R"("mode":1)"), "\"mode\" must be a string, one of off, guide, constrain"},
      {axis(R"("mode":"constrain")"), "missing \"entry_m\": the entry point E [x, y, z] in m"},
      {axis(R"("mode":"guide","entry_m":[0,0,0])"), "missing \"target_m\""},
      {axis(R"("mode":"guide","entry_m":[0,0],"target_m":[0,0,1])"),
       "\"entry_m\" must be an array of 3 numbers [x, y, z]"},
      {axis(R"("mode":"guide","entry_m":[0,0,0,0],"target_m":[0,0,1])"),
       "\"entry_m\" must be an array of 3 numbers"},
      {axis(R"("mode":"guide","entry_m":"0,0,0","target_m":[0,0,1])"),
       "\"entry_m\" must be an array of 3 numbers"},
      {axis(R"("mode":"guide","entry_m":{"x":0},"target_m":[0,0,1])"),
       "\"entry_m\" must be an array of 3 numbers"},
      {axis(R"("mode":"guide","entry_m":[0,"1",0],"target_m":[0,0,1])"),
       "\"entry_m\" must be an array of 3 numbers [x, y, z] (element 1 is string)"},
      {axis(R"("mode":"guide","entry_m":[0,null,0],"target_m":[0,0,1])"), "(element 1 is null)"},
      {axis(R"("mode":"guide","entry_m":[[0],0,0],"target_m":[0,0,1])"), "(element 0 is array)"},
      {axis(R"("mode":"guide","entry_m":[0,true,0],"target_m":[0,0,1])"), "(element 1 is boolean)"},
      {axis(R"("mode":"guide","entry_m":[0,1e999,0],"target_m":[0,0,1])"), "number out of range"},
      {axis(R"("mode":"guide","entry_m":[0,NaN,0],"target_m":[0,0,1])"), "malformed JSON"},
      {axis(R"("mode":"guide","entry_m":[0,Infinity,0],"target_m":[0,0,1])"), "malformed JSON"},
      {axis(R"("mode":"guide","entry_m":[0,6,0],"target_m":[0,0,1])"),
       "entry_m[1] = 6 out of range; allowed: -5..5"},
      {axis(R"("mode":"guide","entry_m":[0,0,0],"target_m":[0,0,-1e308])"),
       "target_m[2] = -1e+308 out of range; allowed: -5..5"},
      {axis(R"("mode":"guide","entry_m":[[[[[0]]]]],"target_m":[0,0,1])"),
       "request nested deeper than 4 levels"},
      {axis(R"("mode":"constrain","entry_m":[0.1,0,0],"target_m":[0.1,0,0])"),
       "\"target_m\": '[0.1, 0, 0]' lies 0 m from the entry point [0.1, 0, 0]; allowed: at least "
       "0.001 m from it"},
      {axis(R"("mode":"constrain","entry_m":[0.1,0,0],"target_m":[0.1,0,0.0005])"),
       "allowed: at least 0.001 m from it"},
      {axis(R"("mode":"guide",)" + kPoints + R"(,"guide_factor":1.5)"),
       "guide_factor = 1.5 out of range; allowed: 0..1"},
      {axis(R"("mode":"guide",)" + kPoints + R"(,"guide_factor":"0.2")"),
       "\"guide_factor\" must be a number"},
      {axis(R"("mode":"guide",)" + kPoints + R"(,"depth_stop":1)"),
       "\"depth_stop\" must be true or false"},
      {axis(R"("mode":"guide",)" + kPoints + R"(,"align_tool":"yes")"),
       "\"align_tool\" must be true or false"},
      {axis(R"("mode":"guide",)" + kPoints + R"(,"depth_margin_m":-0.001)"),
       "depth_margin_m = -0.001 out of range; allowed: 0..10"},
      {axis(R"("mode":"guide",)" + kPoints + R"(,"depth_margin_m":0.5)"),
       "\"depth_margin_m\": '0.5' is not allowed; allowed: 0..the axis length 0.1"},
      {axis(R"("mode":"guide",)" + kPoints + R"(,"entry":[0,0,0])"),
       "unknown key \"entry\" for fixture-axis; allowed: cmd, id, mode, entry_m, target_m, "
       "guide_factor, depth_stop, depth_margin_m, align_tool"},
      {axis(R"("mode":"guide",)" + kPoints + R"(,"capture_speed_m_s":0.01)"),
       "unknown key \"capture_speed_m_s\" for fixture-axis"},
      {axis(R"("mode":"guide",)" + kPoints + R"(,"entry_m":[0,0,0])"),
       "key \"entry_m\" given twice"},
      // fixture-region
      {R"({"cmd":"fixture-region"})", "missing \"shape\": sphere, box or half_space"},
      {region(R"("shape":"cone")"), "unknown shape \"cone\"; allowed: sphere, box, half_space"},
      {region(R"("shape":"half-space")"), "unknown shape \"half-space\""},
      {region(R"("shape":["sphere"])"), "\"shape\" must be a string"},
      {region(R"("radius":1)"),
       "unknown key \"radius\" for fixture-region; allowed: cmd, id, shape"},
      {region(R"("shape":"sphere","centre_m":[0,0,0])"), "missing \"radius_m\": the radius in m"},
      {region(R"("shape":"sphere","radius_m":0.1)"), "missing \"centre_m\""},
      {region(R"("shape":"sphere","centre_m":[0,0,0],"radius_m":0)"),
       "radius_m = 0 out of range; allowed: > 0 and <= 2"},
      {region(R"("shape":"sphere","centre_m":[0,0,0],"radius_m":-1)"),
       "radius_m = -1 out of range"},
      {region(R"("shape":"sphere","centre_m":[0,0,0],"radius_m":[1])"),
       "\"radius_m\" must be a number"},
      {region(R"("shape":"sphere","centre_m":[0,0,0],"radius_m":0.1,"min_m":[0,0,0])"),
       "unknown key \"min_m\" for fixture-region with shape sphere; allowed: cmd, id, shape, "
       "centre_m, radius_m"},
      {region(R"("shape":"box","min_m":[0,0,0],"max_m":[1,1,1],"normal":[0,0,1])"),
       "unknown key \"normal\" for fixture-region with shape box; allowed: cmd, id, shape, min_m, "
       "max_m"},
      {region(R"("shape":"box","min_m":[0.2,0,0],"max_m":[0.1,0.5,0.5])"),
       "\"max_m\": '[0.1, 0.5, 0.5]' is not above min_m [0.2, 0, 0] on every axis"},
      {region(R"("shape":"box","min_m":[0,0,0],"max_m":[0,1,1])"), "is not above min_m"},
      {region(R"("shape":"half_space","point_m":[0,0,0],"normal":[0,0,0])"),
       "\"normal\": '[0, 0, 0]' is not allowed; allowed: a finite, non-zero direction"},
      {region(R"("shape":"half_space","point_m":[0,0,0],"normal":[0,0,2])"),
       "normal[2] = 2 out of range; allowed: -1..1"},
      {region(R"("shape":"half_space","point_m":[0,0,0])"), "missing \"normal\""},
      // fixture-clear, fixture-list
      {R"({"cmd":"fixture-clear","what":"everything"})",
       "unknown what \"everything\"; allowed: axis, regions, all"},
      {R"({"cmd":"fixture-clear","what":1})", "\"what\" must be a string"},
      {R"({"cmd":"fixture-clear","what":"axis","mode":"off"})",
       "unknown key \"mode\" for fixture-clear; allowed: cmd, id, what"},
      {R"({"cmd":"fixture-list","what":"all"})",
       "unknown key \"what\" for fixture-list; allowed: cmd, id"},
  };
  return kCases;
}

class RefusedFixtureRequest : public ::testing::TestWithParam<std::size_t> {};

TEST_P(RefusedFixtureRequest, GetsItsOwnMessageAndOnlyAControlProtocolError) {
  const Refused& c = refused_cases().at(GetParam());
  SCOPED_TRACE(c.line);
  try {
    (void)parse_control_request(c.line);
    FAIL() << "accepted";
  } catch (const ControlProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos)
        << "expected '" << c.message << "', got: " << e.what();
    EXPECT_EQ(json::parse(error_reply(e.what()))["ok"], false);
  } catch (const std::exception& e) {
    FAIL() << "escaped as another exception: " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Table, RefusedFixtureRequest,
                         ::testing::Range<std::size_t>(0, refused_cases().size()));

TEST(AcceptedFixtureRequest, AxisCarriesEveryField) {
  const ControlRequest r = parse_control_request(
      R"({"cmd":"fixture-axis","mode":"constrain","entry_m":[0.45,0.1,0.3],"target_m":[0.45,0.1,0.2],"guide_factor":0.3,"depth_stop":false,"depth_margin_m":0.001,"align_tool":false,"id":4})");
  EXPECT_EQ(r.kind, RequestKind::kFixtureAxis);
  EXPECT_EQ(r.id, 4);
  EXPECT_EQ(r.fixture.kind, FixtureChangeKind::kSetAxis);
  const AxisSpec& a = r.fixture.axis;
  EXPECT_EQ(a.mode, control::AxisMode::kConstrain);
  EXPECT_EQ(a.entry_m, (std::array<double, 3>{0.45, 0.1, 0.3}));
  EXPECT_EQ(a.target_m, (std::array<double, 3>{0.45, 0.1, 0.2}));
  EXPECT_DOUBLE_EQ(a.guide_factor, 0.3);
  EXPECT_FALSE(a.depth_stop);
  EXPECT_DOUBLE_EQ(a.depth_margin_m, 0.001);
  EXPECT_FALSE(a.align_tool);
  EXPECT_EQ(r.k, 0.0);
  EXPECT_TRUE(r.file.empty());
  // The defaults of AxisSpec for what is not given; mode off needs no points.
  const ControlRequest d = parse_control_request(
      R"({"cmd":"fixture-axis","mode":"guide","entry_m":[0,0,0],"target_m":[0,0,1]})");
  EXPECT_DOUBLE_EQ(d.fixture.axis.guide_factor, AxisSpec{}.guide_factor);
  EXPECT_TRUE(d.fixture.axis.depth_stop);
  EXPECT_TRUE(d.fixture.axis.align_tool);
  EXPECT_EQ(d.fixture.axis.depth_margin_m, 0.0);
  const ControlRequest off = parse_control_request(R"({"cmd":"fixture-axis","mode":"off"})");
  EXPECT_EQ(off.fixture.kind, FixtureChangeKind::kSetAxis);
  EXPECT_EQ(off.fixture.axis.mode, control::AxisMode::kOff);
  // Points at the ends of the range, integers and exponents.
  const ControlRequest edge = parse_control_request(
      R"({"cmd":"fixture-axis","mode":"guide","entry_m":[-5,5,0],"target_m":[5e0,-5,-0.0]})");
  EXPECT_EQ(edge.fixture.axis.entry_m, (std::array<double, 3>{-5.0, 5.0, 0.0}));
}

TEST(AcceptedFixtureRequest, EachShapeWithItsKeys) {
  const ControlRequest s = parse_control_request(
      R"({"cmd":"fixture-region","shape":"sphere","centre_m":[0.4,0,0.25],"radius_m":0.02})");
  EXPECT_EQ(s.kind, RequestKind::kFixtureRegion);
  EXPECT_EQ(s.fixture.kind, FixtureChangeKind::kAddRegion);
  EXPECT_EQ(s.fixture.region.shape, control::RegionShape::kSphere);
  EXPECT_EQ(s.fixture.region.a, (std::array<double, 3>{0.4, 0.0, 0.25}));
  EXPECT_DOUBLE_EQ(s.fixture.region.radius_m, 0.02);
  const ControlRequest b = parse_control_request(
      R"({"cmd":"fixture-region","shape":"box","min_m":[0.3,-0.1,0],"max_m":[0.4,0.1,0.1]})");
  EXPECT_EQ(b.fixture.region.shape, control::RegionShape::kBox);
  EXPECT_EQ(b.fixture.region.a, (std::array<double, 3>{0.3, -0.1, 0.0}));
  EXPECT_EQ(b.fixture.region.b, (std::array<double, 3>{0.4, 0.1, 0.1}));
  const ControlRequest h = parse_control_request(
      R"({"shape":"half_space","normal":[0,0,-1],"point_m":[0,0,0.05],"cmd":"fixture-region"})");
  EXPECT_EQ(h.fixture.region.shape, control::RegionShape::kHalfSpace);
  EXPECT_EQ(h.fixture.region.a, (std::array<double, 3>{0.0, 0.0, 0.05}));
  EXPECT_EQ(h.fixture.region.b, (std::array<double, 3>{0.0, 0.0, -1.0}));
}

TEST(AcceptedFixtureRequest, ClearAndList) {
  EXPECT_EQ(parse_control_request(R"({"cmd":"fixture-clear"})").fixture.kind,
            FixtureChangeKind::kClearAll);
  EXPECT_EQ(parse_control_request(R"({"cmd":"fixture-clear","what":"all"})").fixture.kind,
            FixtureChangeKind::kClearAll);
  EXPECT_EQ(parse_control_request(R"({"cmd":"fixture-clear","what":"axis"})").fixture.kind,
            FixtureChangeKind::kClearAxis);
  EXPECT_EQ(parse_control_request(R"({"cmd":"fixture-clear","what":"regions"})").fixture.kind,
            FixtureChangeKind::kClearRegions);
  EXPECT_EQ(parse_control_request(R"({"cmd":"fixture-list","id":"x"})").kind,
            RequestKind::kFixtureList);
  EXPECT_EQ(to_string(RequestKind::kFixtureList), "fixture-list");
  EXPECT_EQ(to_string(RequestKind::kFixtureAxis), "fixture-axis");
}

TEST(FixtureChangeProblem, TheWorkspaceBoxIsTheServersCheck) {
  const std::array<double, 3> lo{-1.0, -1.0, 0.0};
  const std::array<double, 3> hi{1.0, 1.0, 1.6};
  FixtureChange c =
      parse_control_request(
          R"({"cmd":"fixture-axis","mode":"constrain","entry_m":[0.5,0,0.3],"target_m":[0.5,0,-0.1]})")
          .fixture;
  EXPECT_EQ(fixture_change_problem(c, lo, hi),
            "\"target_m\": '[0.5, 0, -0.1]' is outside the workspace box [-1, -1, 0] .. [1, 1, "
            "1.6]; allowed: a point inside it (slave.workspace)");
  c.axis.target_m = {0.5, 0.0, 0.2};
  EXPECT_EQ(fixture_change_problem(c, lo, hi), "");
  FixtureChange r =
      parse_control_request(
          R"({"cmd":"fixture-region","shape":"sphere","centre_m":[0,0,-0.5],"radius_m":0.1})")
          .fixture;
  EXPECT_NE(fixture_change_problem(r, lo, hi).find("\"centre_m\": '[0, 0, -0.5]' is outside"),
            std::string::npos);
  FixtureChange b = parse_control_request(
                        R"({"cmd":"fixture-region","shape":"box","min_m":[2,2,2],"max_m":[3,3,3]})")
                        .fixture;
  EXPECT_NE(fixture_change_problem(b, lo, hi).find("does not overlap the workspace box"),
            std::string::npos);
  EXPECT_EQ(fixture_change_problem(FixtureChange{}, lo, hi), "");  // a clear
}

TEST(FixtureStatusJson, AxisRegionsContactAndForce) {
  StatusSnapshot s;
  FixtureStatus& f = s.fixtures;
  f.axis.mode = control::AxisMode::kGuide;
  f.axis.entry_m = {0.5, 0.0, 0.3};
  f.axis.target_m = {0.5, 0.0, 0.2};
  f.axis.guide_factor = 0.25;
  f.axis.depth_margin_m = 0.002;
  f.axis.align_tool = false;
  f.region_count = 3;
  f.regions[0] = {control::RegionShape::kSphere, {0.4, 0.0, 0.25}, {}, 0.02};
  f.regions[1] = {control::RegionShape::kBox, {0.3, -0.1, 0.0}, {0.4, 0.1, 0.1}, 0.0};
  f.regions[2] = {control::RegionShape::kHalfSpace, {0.0, 0.0, 0.05}, {0.0, 0.0, -1.0}, 0.0};
  f.regions[3] = {control::RegionShape::kSphere, {9.0, 9.0, 9.0}, {}, 1.0};  // not in use
  f.axis_distance_m = 0.001;
  f.depth_m = 0.05;
  f.to_stop_m = 0.048;
  f.region_contact = 1;
  f.limited = true;
  f.guarded_cycles = 12;
  f.contact_cycles = 40;
  s.haptics = {true, {0.1, -0.2, 0.3}, 0.374, 0.9, 1e-5, -2e-5, 0.5, 7, 3};
  const json j = status_to_json(s);
  ASSERT_TRUE(j.contains("fixtures")) << j.dump();
  const json& fj = j["fixtures"];
  EXPECT_EQ(fj, fixtures_to_json(f));
  EXPECT_EQ(fj["axis"]["mode"], "guide");
  EXPECT_EQ(fj["axis"]["entry_m"], json::array({0.5, 0.0, 0.3}));
  EXPECT_EQ(fj["axis"]["target_m"], json::array({0.5, 0.0, 0.2}));
  EXPECT_EQ(fj["axis"]["guide_factor"], 0.25);
  EXPECT_EQ(fj["axis"]["depth_stop"], true);
  EXPECT_EQ(fj["axis"]["depth_margin_m"], 0.002);
  EXPECT_EQ(fj["axis"]["align_tool"], false);
  ASSERT_EQ(fj["regions"].size(), 3U);
  EXPECT_EQ(fj["regions"][0],
            (json{{"shape", "sphere"}, {"centre_m", {0.4, 0.0, 0.25}}, {"radius_m", 0.02}}));
  EXPECT_EQ(fj["regions"][1],
            (json{{"shape", "box"}, {"min_m", {0.3, -0.1, 0.0}}, {"max_m", {0.4, 0.1, 0.1}}}));
  EXPECT_EQ(
      fj["regions"][2],
      (json{{"shape", "half_space"}, {"point_m", {0.0, 0.0, 0.05}}, {"normal", {0.0, 0.0, -1.0}}}));
  EXPECT_EQ(fj["axis_distance_m"], 0.001);
  EXPECT_EQ(fj["depth_m"], 0.05);
  EXPECT_EQ(fj["to_stop_m"], 0.048);
  EXPECT_EQ(fj["region_contact"], 1);
  EXPECT_EQ(fj["limited"], true);
  EXPECT_EQ(fj["guarded"], false);
  EXPECT_EQ(fj["guarded_cycles"], 12);
  EXPECT_EQ(fj["contact_cycles"], 40);
  f.region_contact = -1;
  EXPECT_TRUE(fixtures_to_json(f)["region_contact"].is_null());
  f.region_contact = control::FixtureSet::kWorkspaceRegion;
  EXPECT_EQ(fixtures_to_json(f)["region_contact"], "workspace");
  const json& h = j["haptics"];
  EXPECT_EQ(h, (json{{"enabled", true},
                     {"force_n", {0.1, -0.2, 0.3}},
                     {"force_norm_n", 0.374},
                     {"max_force_n", 0.9},
                     {"energy_j", 1e-5},
                     {"min_energy_j", -2e-5},
                     {"passivity_damping", 0.5},
                     {"passivity_cycles", 7},
                     {"clamped_cycles", 3}}));
  // No fixture: mode off, no regions, no contact.
  const json none = status_to_json(StatusSnapshot{});
  EXPECT_EQ(none["fixtures"]["axis"]["mode"], "off");
  EXPECT_TRUE(none["fixtures"]["regions"].empty());
  EXPECT_TRUE(none["fixtures"]["region_contact"].is_null());
  EXPECT_EQ(none["haptics"]["enabled"], false);
}

TEST(ReplyName, LoopCommandsAnswerToTheirRequestNames) {
  ControlCommand c;
  c.type = CommandType::kSetScale;
  EXPECT_EQ(reply_name(c), "set-scale");
  c.type = CommandType::kFixture;
  c.fixture.kind = FixtureChangeKind::kSetAxis;
  EXPECT_EQ(reply_name(c), "fixture-axis");
  c.fixture.kind = FixtureChangeKind::kAddRegion;
  EXPECT_EQ(reply_name(c), "fixture-region");
  for (const auto kind : {FixtureChangeKind::kClearAxis, FixtureChangeKind::kClearRegions,
                          FixtureChangeKind::kClearAll}) {
    c.fixture.kind = kind;
    EXPECT_EQ(reply_name(c), "fixture-clear");
  }
}

}  // namespace
}  // namespace teleop::daemon
