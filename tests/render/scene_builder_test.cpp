// The abstract scene and the camera model, without GL.
#include "engine/errors.h"
#include "engine/render/scene_builder.h"
#include "engine/render/video.h"
#include "tests/render/test_worlds.h"

#include <gtest/gtest.h>

#include <cmath>

namespace skystop::render {
namespace {

TEST(CameraModel, TargetProjectsToTheImageCentre) {
  for (int mode = 0; mode < 3; ++mode) {
    const World w = test::SmallWorld();
    FrameInput in = StartPose(w);
    const Camera cam = MakeCamera(static_cast<CameraMode>(mode), in, 4.0f / 3.0f);
    Eigen::Vector2f px;
    ASSERT_TRUE(ProjectToPixel(cam, 640, 480, cam.target, &px)) << ToString(static_cast<CameraMode>(mode));
    EXPECT_NEAR(px.x(), 320.0f, 1e-2f);
    EXPECT_NEAR(px.y(), 240.0f, 1e-2f);
  }
}

TEST(CameraModel, LeftIsLeftAndUpIsUp) {
  Camera cam;
  cam.eye = Eigen::Vector3f(0, 0, 1);
  cam.target = Eigen::Vector3f(5, 0, 1);
  Eigen::Vector2f left, up;
  ASSERT_TRUE(ProjectToPixel(cam, 640, 480, Eigen::Vector3f(5, 1, 1), &left));
  ASSERT_TRUE(ProjectToPixel(cam, 640, 480, Eigen::Vector3f(5, 0, 2), &up));
  EXPECT_LT(left.x(), 320.0f);  // +y world is left when looking along +x
  EXPECT_LT(up.y(), 240.0f);    // +z is up (pixel rows grow downwards)
  Eigen::Vector2f behind;
  EXPECT_FALSE(ProjectToPixel(cam, 640, 480, Eigen::Vector3f(-5, 0, 1), &behind));
}

// The top camera over a window centred on the vehicle: 20 m across the shorter side by
// default, the vehicle at the centre wherever it is; 0: the whole arena.
TEST(CameraModel, TopViewCentresOnTheVehicleOverItsWindow) {
  const World w = test::ForestWorld(40);
  FrameInput in = StartPose(w);
  in.p_W = Eigen::Vector3d(7, -3, 1.5);
  const Camera cam = MakeCamera(CameraMode::kTop, in, 16.0f / 9.0f);
  Eigen::Vector2f px;
  ASSERT_TRUE(ProjectToPixel(cam, 1280, 720, in.p_W.cast<float>(), &px));
  EXPECT_NEAR(px.x(), 640, 1);
  EXPECT_NEAR(px.y(), 360, 1);
  // 10 m north of the vehicle is the top edge of the picture (20 m across its height).
  ASSERT_TRUE(ProjectToPixel(cam, 1280, 720, Eigen::Vector3f(7, 7, 0), &px));
  EXPECT_NEAR(px.y(), 0, 2);
  const Camera wide = MakeCamera(CameraMode::kTop, in, 16.0f / 9.0f, 40.0f);
  ASSERT_TRUE(ProjectToPixel(wide, 1280, 720, Eigen::Vector3f(7, 7, 0), &px));
  EXPECT_NEAR(px.y(), 180, 2);
}

// The levelled first-person camera keeps the horizon level while the body pitches and rolls.
TEST(CameraModel, LevelFpvIgnoresRollAndPitch) {
  const World w = test::ForestWorld(40);
  FrameInput in = StartPose(w);
  in.q_WB = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX());
  const Camera level = MakeCamera(CameraMode::kFpvLevel, in, 1.5f);
  EXPECT_TRUE(level.up.isApprox(Eigen::Vector3f::UnitZ()));
  EXPECT_NEAR((level.target - level.eye).z(), 0.0f, 1e-5f);
  EXPECT_NEAR(std::atan2((level.target - level.eye).y(), (level.target - level.eye).x()), 0.7f, 1e-4f);
  const Camera body = MakeCamera(CameraMode::kFpv, in, 1.5f);
  EXPECT_FALSE(body.up.isApprox(Eigen::Vector3f::UnitZ(), 1e-2f));
  // Close follow sits nearer the vehicle than follow.
  const float d_close = (MakeCamera(CameraMode::kClose, in, 1.5f).eye - in.p_W.cast<float>()).norm();
  const float d_follow = (MakeCamera(CameraMode::kFollow, in, 1.5f).eye - in.p_W.cast<float>()).norm();
  EXPECT_LT(d_close, 0.7f * d_follow);
}

TEST(CameraModel, TopViewShowsTheWholeArena) {
  const World w = test::ForestWorld(40);
  const FrameInput in = StartPose(w);
  const Camera cam = MakeCamera(CameraMode::kTop, in, 16.0f / 9.0f, 0.0f);
  for (const auto& c : {w.bounds_min, w.bounds_max}) {
    Eigen::Vector2f px;
    ASSERT_TRUE(ProjectToPixel(cam, 1280, 720, Eigen::Vector3f(c.x(), c.y(), 0), &px));
    EXPECT_GE(px.x(), 0);
    EXPECT_LE(px.x(), 1280);
    EXPECT_GE(px.y(), 0);
    EXPECT_LE(px.y(), 720);
  }
}

TEST(CameraRig, FollowSmoothingRunsOnSimTimeAndIsDeterministic) {
  // An empty arena: this is about the smoothing, not about obstacles in the view.
  World w = test::SmallWorld();
  w.obstacles.clear();
  auto run = [&](std::vector<Camera>* out) {
    CameraRig rig(CameraMode::kFollow);
    FrameInput in = StartPose(w);
    for (int k = 0; k <= 60; ++k) {
      in.t = k / 30.0;
      in.p_W = w.start_W + Eigen::Vector3d(2.0 * in.t, 0, 0);  // 2 m/s along x
      out->push_back(rig.Update(in, 1.5f));
    }
  };
  std::vector<Camera> a, b;
  run(&a);
  run(&b);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].eye, b[i].eye);
    EXPECT_EQ(a[i].target, b[i].target);
  }
  // First frame snaps to the goal pose; later frames lag behind the moving vehicle.
  FrameInput in0 = StartPose(w);
  EXPECT_TRUE(a[0].eye.isApprox(MakeCamera(CameraMode::kFollow, in0, 1.5f).eye));
  FrameInput in_end = StartPose(w);
  in_end.p_W = w.start_W + Eigen::Vector3d(4.0, 0, 0);
  const Camera goal = MakeCamera(CameraMode::kFollow, in_end, 1.5f);
  EXPECT_LT(a.back().eye.x(), goal.eye.x());
  EXPECT_GT(a.back().eye.x(), goal.eye.x() - 1.0f);
}

// A wall across a line, as a box 0.2 m thick and 3.2 m wide and tall, centred at c.
Obstacle WallAcross(const Eigen::Vector3d& c, const Eigen::Vector3d& along) {
  Obstacle wall;
  wall.type = Obstacle::Type::kBox;
  wall.origin_W = c;
  wall.size = Eigen::Vector3d(0.2, 3.2, 3.2);
  wall.yaw = std::atan2(along.y(), along.x());
  wall.name = "wall";
  return wall;
}

TEST(CameraRig, FollowCameraPullsInFrontOfAnObstacleBetweenItAndTheVehicle) {
  World w = test::SmallWorld();
  w.obstacles.clear();
  FrameInput in = StartPose(w);
  in.world = &w;
  CameraRig free_rig(CameraMode::kFollow);
  const Camera free_cam = free_rig.Update(in, 1.5f);
  const Eigen::Vector3d eye = free_cam.eye.cast<double>(), v = in.p_W;
  // A wall across the line of sight, halfway between the free eye and the vehicle.
  const Obstacle wall = WallAcross(0.5 * (eye + v), v - eye);
  w.obstacles.push_back(wall);
  CameraRig rig(CameraMode::kFollow);
  const Camera cam = rig.Update(in, 1.5f);
  const Eigen::Vector3d e = cam.eye.cast<double>();
  const double len = (v - e).norm();
  double t;
  EXPECT_FALSE(wall.Raycast(e, (v - e) / len, len, &t)) << "the wall still hides the vehicle";
  EXPECT_LT((e - v).norm(), (eye - v).norm());
  EXPECT_GT(wall.SignedDistance(e), 0.0) << "the eye is inside the wall";
}

TEST(CameraRig, AnObstacleJustAheadBringsTheLookAtPointBackNotTheEyePastTheVehicle) {
  // Held 0.5 m in front of a wall: the look-at point (1.6 m ahead) would be behind it. The
  // sight lines are cast from the vehicle, so the eye stays behind the vehicle and the
  // look-at point comes back in front of the wall.
  World w = test::SmallWorld();
  w.obstacles.clear();
  FrameInput in = StartPose(w);
  in.world = &w;
  const Eigen::Vector3d fwd(std::cos(w.start_yaw), std::sin(w.start_yaw), 0);
  w.obstacles.push_back(WallAcross(in.p_W + 0.6 * fwd, fwd));
  CameraRig rig(CameraMode::kFollow);
  const Camera cam = rig.Update(in, 1.5f);
  const Eigen::Vector3d e = cam.eye.cast<double>(), c = cam.target.cast<double>();
  EXPECT_LT((e - in.p_W).dot(fwd), -1.0) << "the eye went past the vehicle";
  EXPECT_LT((c - in.p_W).dot(fwd), 0.5 - 0.2) << "the look-at point is in or behind the wall";
  Eigen::Vector2f px;
  EXPECT_TRUE(ProjectToPixel(cam, 640, 480, in.p_W.cast<float>(), &px));
}

TEST(SceneBuilder, OneInstancePerObstacleAndTheVehicle) {
  const World w = test::SmallWorld();
  FrameInput in = StartPose(w);
  SceneOptions so;
  Scene s;
  BuildScene(in, MakeCamera(CameraMode::kFollow, in, 4.0f / 3.0f), so, &s);
  int boxes = 0, trunks = 0, rotors = 0, goal = 0;
  for (const Instance& i : s.instances) {
    boxes += i.material == Material::kCardboard;
    trunks += i.material == Material::kBark;
    rotors += i.material == Material::kRotor;
    goal += i.material == Material::kGoal;
  }
  EXPECT_EQ(boxes, 1);
  EXPECT_EQ(trunks, 3);
  EXPECT_EQ(rotors, 4);
  EXPECT_EQ(goal, 1);
  EXPECT_TRUE(s.minimap.enabled);
  EXPECT_FALSE(s.texts.empty());

  so.hud = false;
  so.vehicle = false;
  BuildScene(in, MakeCamera(CameraMode::kTop, in, 4.0f / 3.0f), so, &s);
  EXPECT_TRUE(s.texts.empty());
  EXPECT_FALSE(s.minimap.enabled);  // the main view is already the map
  for (const Instance& i : s.instances) EXPECT_NE(i.material, Material::kRotor);
}

TEST(SceneBuilder, SafetyOverlayMarksEveryDiagnostic) {
  const World w = test::SmallWorld();
  FrameInput in = StartPose(w);  // at (0, 0, 1.5)
  safety::Diagnostics d;
  // Queried points: one near the vehicle, one beyond the drawn radius, one of the floor.
  d.queried_W = {Eigen::Vector3d(1.6, 0, 1.5), Eigen::Vector3d(3.6, 0.2, 1.5), Eigen::Vector3d(1.0, 0.3, 0.05)};
  d.grid_W = {Eigen::Vector3d(1, 1, 1.5), Eigen::Vector3d(1, -1, 1.5), Eigen::Vector3d(1, 0, 2)};
  d.grid_cost = {0.1, 0.5, 0.9};
  d.sampled_W = {Eigen::Vector3d(1, 1, 1.5), Eigen::Vector3d(1, -1, 1.5)};
  d.sampled_verdict = {3, 1};
  d.stop_path_W = {Eigen::Vector3d(0, 0, 1.5), Eigen::Vector3d(0.5, 0.2, 1.5), Eigen::Vector3d(1, -1, 1.5)};
  in.diag = &d;
  in.has_safety = true;
  in.state = safety::SupervisorState::kStopping;
  in.plan_age_s = 0.2;
  struct Count {
    int crosses = 0, rings = 0, discs = 0;
    bool thick = false;
    float candidate_alpha = 0;
  };
  auto count = [&] {
    Scene s;
    BuildScene(in, MakeCamera(CameraMode::kFollow, in, 4.0f / 3.0f), SceneOptions{}, &s);
    Count c;
    for (const Point& p : s.points) {
      if (!(p.layers & kLayerMain) || p.shape == PointShape::kSquare) continue;
      c.crosses += p.shape == PointShape::kCross;
      c.rings += p.shape == PointShape::kRing;
      c.discs += p.shape == PointShape::kDisc;
      if (p.p_W == Eigen::Vector3f(1, 0, 2)) c.candidate_alpha = p.rgba.w();
    }
    for (const Polyline& l : s.lines) c.thick = c.thick || (l.points_W.size() == 3 && l.width_px >= 4);
    return c;
  };
  // Just after the plan: the rejected candidate's cross, the grid, the chosen escape point
  // (ring and dot at the stop path's end), the near queried point; the stop path thick.
  Count c = count();
  EXPECT_EQ(c.crosses, 1);
  EXPECT_EQ(c.rings, 1);
  EXPECT_EQ(c.discs, 3 + 1 + 1);
  EXPECT_TRUE(c.thick);
  const float fresh = c.candidate_alpha;
  EXPECT_GT(fresh, 0.0f);
  // Fading: fainter at 0.7 s, gone after a second; the stop path and escape point stay.
  in.plan_age_s = 0.7;
  c = count();
  EXPECT_GT(c.candidate_alpha, 0.0f);
  EXPECT_LT(c.candidate_alpha, 0.5f * fresh);
  in.plan_age_s = 1.2;
  c = count();
  EXPECT_EQ(c.crosses, 0);
  EXPECT_EQ(c.rings, 1);
  EXPECT_EQ(c.discs, 1 + 1);
  EXPECT_TRUE(c.thick);
  // Control returned: neither candidates nor the stop path; the monitor's near points only.
  in.state = safety::SupervisorState::kMonitoring;
  in.plan_age_s = 0.2;
  c = count();
  EXPECT_EQ(c.crosses + c.rings, 0);
  EXPECT_EQ(c.discs, 1);
  EXPECT_FALSE(c.thick);
}

// An arena of ordinary size has one shadow map over all of it, the same from wherever the
// camera looks (so the renderer never redraws it: that was a 10 ms hitch every few seconds);
// a large one gets a map that follows the camera.
TEST(SceneBuilder, ShadowMapCoversTheArenaAndStaysPutWhileTheCameraMoves) {
  for (const bool large : {false, true}) {
    World w = test::ForestWorld(40);
    if (large) w.bounds_max.x() = 400;
    FrameInput a = StartPose(w), b = StartPose(w);
    b.p_W += Eigen::Vector3d(20, 4, 0.5);
    Scene sa, sb;
    BuildScene(a, MakeCamera(CameraMode::kFollow, a, 1.5f), SceneOptions{}, &sa);
    BuildScene(b, MakeCamera(CameraMode::kFollow, b, 1.5f), SceneOptions{}, &sb);
    if (!large) {
      EXPECT_EQ(sa.lighting.shadow_center_W, sb.lighting.shadow_center_W);
      EXPECT_EQ(sa.lighting.shadow_radius, sb.lighting.shadow_radius);
      // Every obstacle is inside the map's radius.
      for (const Obstacle& o : w.obstacles)
        EXPECT_LE((o.origin_W.head<2>().cast<float>() - sa.lighting.shadow_center_W.head<2>()).norm(),
                  sa.lighting.shadow_radius);
    } else {
      EXPECT_NE(sa.lighting.shadow_center_W, sb.lighting.shadow_center_W);
    }
  }
}

TEST(Parsing, CameraModeAndVideoSize) {
  EXPECT_EQ(ParseCameraMode("fpv"), CameraMode::kFpv);
  EXPECT_EQ(ParseCameraMode("fpv-level"), CameraMode::kFpvLevel);
  EXPECT_EQ(ParseCameraMode("close"), CameraMode::kClose);
  for (int m = 0; m < kCameraModeCount; ++m)
    EXPECT_EQ(ParseCameraMode(ToString(static_cast<CameraMode>(m))), static_cast<CameraMode>(m));
  EXPECT_THROW(ParseCameraMode("chase"), InputError);
  int w = 0, h = 0;
  ParseVideoSize("1280x720", &w, &h);
  EXPECT_EQ(w, 1280);
  EXPECT_EQ(h, 720);
  for (const char* bad : {"1280", "1281x720", "8x8", "8000x720", "axb", "640x480x2", "-640x480"})
    EXPECT_THROW(ParseVideoSize(bad, &w, &h), InputError) << bad;
}

}  // namespace
}  // namespace skystop::render

namespace skystop::render {
namespace {

// A trainee held in front of a tree and pushing into it is coached in words after a few
// seconds: what blocks the way, where, and the accepted push nearest the one refused; the
// C_stop figures go to the detail line.
TEST(Guidance, AHoldIsCoachedInPlainWordsAfterAFewSeconds) {
  World w = test::SmallWorld();
  w.obstacles.clear();
  Obstacle trunk;
  trunk.type = Obstacle::Type::kCylinder;
  trunk.origin_W = Eigen::Vector3d(1.4, 0, 0);
  trunk.radius = 0.3;
  trunk.height = 6;
  trunk.tag = "trunk";
  w.obstacles.push_back(trunk);
  FrameInput in;
  in.world = &w;
  in.p_W = Eigen::Vector3d(0, 0, 1.5);
  in.has_safety = true;
  in.safety_mode = "on";
  Guidance& g = in.guidance;
  g.phase = safety::Phase::kRefused;
  g.yaw = 0;
  g.beta = 0.3;
  g.last.reason = safety::Refusal::kCStop;
  g.last.c_stop = -0.09;
  g.last.point_W = Eigen::Vector3d(1.1, 0.02, 1.5);
  g.last.distance = 1.1;
  g.accepted.assign(16, 0);
  g.accepted[4] = g.accepted[6] = g.accepted[7] = 1;  // left, back-left (and one step further)
  g.held_s = 1.0;
  GuidanceText early = DescribeGuidance(in);
  EXPECT_EQ(early.headline.rfind("REFUSED (held 1.0 s)", 0), 0u) << early.headline;
  EXPECT_EQ(early.headline.find("C_stop"), std::string::npos) << early.headline;
  EXPECT_NE(early.detail.find("[C_stop -0.09 < beta 0.30]"), std::string::npos) << early.detail;
  g.held_s = 4.0;
  const GuidanceText coached = DescribeGuidance(in);
  EXPECT_EQ(coached.headline, "A tree 1.1 m ahead: push left or back-left to fly on") << coached.headline;
  EXPECT_NE(coached.detail.find("C_stop -0.09"), std::string::npos) << coached.detail;
  // Nothing accepted: it says so and points at the free yaw.
  g.accepted.assign(16, 0);
  EXPECT_EQ(DescribeGuidance(in).headline, "A tree 1.1 m ahead: no way is clear here; yaw to look around");
}

}  // namespace
}  // namespace skystop::render
