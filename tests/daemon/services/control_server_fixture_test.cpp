// ControlServer's fixture requests against a fake loop end: the ControlCommand each change
// becomes, the loop's answer in the reply, fixture-list from the snapshot, the workspace check,
// and bad fixture requests that never reach the loop.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control_client.hpp"
#include "fake_loop.hpp"
#include "teleop/daemon/services/control_server.hpp"

namespace teleop::daemon {
namespace {

using nlohmann::json;

class ControlServerFixtures : public ::testing::Test {
 protected:
  void SetUp() override {
    cfg_.socket_path = (std::filesystem::temp_directory_path() /
                        ("teleop-fx-" + std::to_string(::getpid()) + "-" +
                         ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".sock"))
                           .string();
    cfg_.workspace_min_m = {-1.0, -1.0, 0.0};
    cfg_.workspace_max_m = {1.0, 1.0, 1.6};
    server_ = std::make_unique<ControlServer>(cfg_, loop_.commands(), loop_.status(), nullptr);
    server_->start();
    client_ = std::make_unique<test::ControlClient>(cfg_.socket_path);
  }
  json ask(const std::string& line) {
    const auto r = client_->request(line);
    EXPECT_TRUE(r.has_value()) << "no reply to " << line;
    return r ? json::parse(*r) : json{};
  }
  FakeLoop loop_;
  ControlServerConfig cfg_;
  std::unique_ptr<ControlServer> server_;
  std::unique_ptr<test::ControlClient> client_;
};

TEST_F(ControlServerFixtures, EachChangeIsOneFixtureCommandAnsweredByTheLoop) {
  json r = ask(
      R"({"cmd":"fixture-axis","mode":"constrain","entry_m":[0.45,0.1,0.3],"target_m":[0.45,0.1,0.2],"depth_margin_m":0.001,"id":"a"})");
  EXPECT_EQ(r, (json{{"ok", true},
                     {"cmd", "fixture-axis"},
                     {"result", "ok"},
                     {"state", "ready"},
                     {"id", "a"}}));
  ControlCommand c = loop_.last_command();
  EXPECT_EQ(c.type, CommandType::kFixture);
  EXPECT_EQ(c.fixture.kind, FixtureChangeKind::kSetAxis);
  EXPECT_EQ(c.fixture.axis.mode, control::AxisMode::kConstrain);
  EXPECT_EQ(c.fixture.axis.entry_m, (std::array<double, 3>{0.45, 0.1, 0.3}));
  EXPECT_EQ(c.fixture.axis.target_m, (std::array<double, 3>{0.45, 0.1, 0.2}));
  EXPECT_DOUBLE_EQ(c.fixture.axis.depth_margin_m, 0.001);
  EXPECT_EQ(c.value, 0.0);

  r = ask(R"({"cmd":"fixture-region","shape":"sphere","centre_m":[0.4,0,0.25],"radius_m":0.02})");
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["cmd"], "fixture-region");
  c = loop_.last_command();
  EXPECT_EQ(c.type, CommandType::kFixture);
  EXPECT_EQ(c.fixture.kind, FixtureChangeKind::kAddRegion);
  EXPECT_EQ(c.fixture.region.shape, control::RegionShape::kSphere);
  EXPECT_EQ(c.fixture.region.a, (std::array<double, 3>{0.4, 0.0, 0.25}));
  EXPECT_DOUBLE_EQ(c.fixture.region.radius_m, 0.02);
  r = ask(
      R"({"cmd":"fixture-region","shape":"half_space","point_m":[0,0,0.05],"normal":[0,0,-1]})");
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(loop_.last_command().fixture.region.b, (std::array<double, 3>{0.0, 0.0, -1.0}));

  // fixture-list: what the loop publishes, without a command to it.
  const int before = loop_.received();
  r = ask(R"({"cmd":"fixture-list","id":9})");
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(r["cmd"], "fixture-list");
  EXPECT_EQ(r["id"], 9);
  EXPECT_EQ(r["fixtures"]["axis"]["mode"], "constrain");
  EXPECT_EQ(r["fixtures"]["axis"]["target_m"], json::array({0.45, 0.1, 0.2}));
  ASSERT_EQ(r["fixtures"]["regions"].size(), 2U);
  EXPECT_EQ(r["fixtures"]["regions"][1]["shape"], "half_space");
  EXPECT_EQ(loop_.received(), before);
  // The status carries the same member.
  EXPECT_EQ(ask(R"({"cmd":"status"})")["status"]["fixtures"], r["fixtures"]);

  r = ask(R"({"cmd":"fixture-clear","what":"regions"})");
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(r["cmd"], "fixture-clear");
  EXPECT_EQ(loop_.last_command().fixture.kind, FixtureChangeKind::kClearRegions);
  EXPECT_TRUE(ask(R"({"cmd":"fixture-list"})")["fixtures"]["regions"].empty());
  r = ask(R"({"cmd":"fixture-clear"})");
  EXPECT_EQ(loop_.last_command().fixture.kind, FixtureChangeKind::kClearAll);
  EXPECT_EQ(ask(R"({"cmd":"fixture-list"})")["fixtures"]["axis"]["mode"], "off");
  EXPECT_EQ(loop_.received(), 5);
}

TEST_F(ControlServerFixtures, TheLoopsRefusalIsTheReply) {
  ASSERT_EQ(ask(R"({"cmd":"engage"})")["ok"], true);
  const json r = ask(R"({"cmd":"fixture-clear","id":2})");
  EXPECT_EQ(r["ok"], false);
  EXPECT_EQ(r["cmd"], "fixture-clear");
  EXPECT_EQ(r["result"], "rejected");
  EXPECT_EQ(r["error"], "fixture changes need the clutch out");
  EXPECT_EQ(r["state"], "following");
  EXPECT_EQ(r["id"], 2);
}

TEST_F(ControlServerFixtures, BadChangesAndPointsOutsideTheWorkspaceNeverReachTheLoop) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {R"({"cmd":"fixture-axis","mode":"constrain","entry_m":[0.5,0,0.3],"target_m":[0.5,0,-0.1]})",
       "\"target_m\": '[0.5, 0, -0.1]' is outside the workspace box [-1, -1, 0] .. [1, 1, 1.6]"},
      {R"({"cmd":"fixture-region","shape":"sphere","centre_m":[0,0,1.7],"radius_m":0.1})",
       "\"centre_m\": '[0, 0, 1.7]' is outside the workspace box"},
      {R"({"cmd":"fixture-region","shape":"box","min_m":[2,2,2],"max_m":[3,3,3]})",
       "does not overlap the workspace box"},
      {R"({"cmd":"fixture-axis","mode":"constrain","entry_m":[0.5,0,0.3],"target_m":[0.5,0,0.3]})",
       "lies 0 m from the entry point"},
      {R"({"cmd":"fixture-axis","mode":"guide"})", "missing \"entry_m\""},
      {R"({"cmd":"fixture-region","shape":"half_space","point_m":[0,0,0.5],"normal":[0,0,0]})",
       "\"normal\": '[0, 0, 0]' is not allowed"},
      {R"({"cmd":"fixture-region","shape":"sphere","centre_m":[0,0,0.5],"radius_m":0.1,"normal":[0,0,1]})",
       "unknown key \"normal\" for fixture-region with shape sphere"},
      {R"({"cmd":"fixture-clear","what":"both"})", "unknown what \"both\""},
      {R"({"cmd":"fixture-list","x":1})", "unknown key \"x\" for fixture-list"},
  };
  for (const auto& [request, expected] : cases) {
    const json r = ask(request);
    EXPECT_EQ(r["ok"], false) << request;
    EXPECT_NE(r.value("error", "").find(expected), std::string::npos)
        << request << " -> " << r.dump();
  }
  EXPECT_EQ(loop_.received(), 0);
  EXPECT_EQ(server_->stats().commands_sent, 0U);
  EXPECT_EQ(ask(R"({"cmd":"status"})")["ok"], true);  // still serving
}

}  // namespace
}  // namespace teleop::daemon
