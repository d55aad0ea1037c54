#pragma once
// The abstract scene: everything one frame shows, as plain data with no GL in it (stage one
// of two, like MuJoCo's mjvScene). The scene builder fills it from a FrameInput; the one
// GlRenderer draws it into whichever GL context is current (an OSMesa buffer or a window).

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace skystop::render {

/// A triangle mesh in its own frame (positions and unit normals per vertex).
struct Mesh {
  std::string name;
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<uint32_t> indices;  ///< triangles, counter-clockwise seen from outside
};

/// Indices of the built-in unit meshes in every scene built by BuildScene.
enum MeshId : int {
  kMeshCube = 0,      ///< [-0.5, 0.5]^3
  kMeshCylinder = 1,  ///< radius 1, z in [0, 1], capped
  kMeshSphere = 2,    ///< radius 1
  kMeshDisc = 3,      ///< radius 1 in the z = 0 plane, facing +z
  kMeshCone = 4,      ///< base radius 1 at z = 0, apex at z = 1
  kMeshGround = 5,    ///< the unit square [-0.5, 0.5]^2 at z = 0, facing +z
  kNumBuiltinMeshes
};

/// The built-in meshes, in MeshId order (shared, built once).
const std::vector<std::shared_ptr<const Mesh>>& BuiltinMeshes();

/// Surface looks the shaders know. Procedural patterns are computed in the fragment shader.
enum class Material : int {
  kMatte = 0,
  kBark = 1,      ///< vertical furrows, for trunks
  kWood = 2,      ///< planks, for shelves
  kConcrete = 3,  ///< panels, for walls and pillars
  kCardboard = 4, ///< boxes
  kPlastic = 5,   ///< glossy, for the vehicle
  kGround = 6,    ///< grass/earth with a 1 m / 5 m grid
  kGoal = 7,      ///< translucent with a bright rim
  kUnlit = 8,     ///< flat colour
  kBlob = 9,      ///< soft round contact shadow (alpha falls off radially)
  kRotor = 10,    ///< translucent blurred rotor disc
};

/// Render layers (bit mask): the main view and the minimap.
enum Layer : uint8_t { kLayerMain = 1, kLayerMinimap = 2, kLayerAll = 3 };

/// One placed mesh.
struct Instance {
  int mesh = kMeshCube;                                    ///< index into Scene::meshes
  Eigen::Matrix4f model_W = Eigen::Matrix4f::Identity();   ///< mesh frame -> world
  Eigen::Vector4f rgba = Eigen::Vector4f::Ones();          ///< alpha < 1: drawn blended
  Material material = Material::kMatte;
  bool cast_shadow = true;
  uint8_t layers = kLayerAll;
};

/// A polyline in the world, drawn with a constant width in pixels.
struct Polyline {
  std::vector<Eigen::Vector3f> points_W;
  Eigen::Vector4f rgba = Eigen::Vector4f::Ones();
  float width_px = 2.0f;
  bool depth_test = true;  ///< false: always on top
  uint8_t layers = kLayerAll;
};

/// Point marker shapes.
enum class PointShape : int {
  kDisc = 0,
  kCross = 1,
  kRing = 2,
  kSquare = 3,  ///< a filled square with a dark edge (observed-map voxels; drawn first, depth-written)
};

/// A world-space marker, sized in metres (clamped to a few pixels minimum).
struct Point {
  Eigen::Vector3f p_W = Eigen::Vector3f::Zero();
  Eigen::Vector4f rgba = Eigen::Vector4f::Ones();
  float size_m = 0.05f;
  PointShape shape = PointShape::kDisc;
  uint8_t layers = kLayerMain;
};

/// Screen text; (x, y) is the top-left of the line box in pixels from the image's top-left.
struct Text {
  std::string text;
  float x = 0, y = 0;
  float size_px = 16;
  Eigen::Vector4f rgba = Eigen::Vector4f::Ones();
  bool shadow = true;  ///< a dark 1 px drop shadow for readability
};

/// Screen rectangle in pixels from the image's top-left.
struct Rect {
  float x = 0, y = 0, w = 0, h = 0;
  Eigen::Vector4f rgba = Eigen::Vector4f::Ones();
};

/// A pinhole (or orthographic) camera. Camera frame: looks along target - eye, `up` roughly up.
struct Camera {
  Eigen::Vector3f eye = Eigen::Vector3f(-3, 0, 2);
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  float fovy = 1.0f;             ///< vertical field of view (rad), perspective only
  float znear = 0.05f, zfar = 300.0f;
  bool ortho = false;
  float ortho_half_height = 10;  ///< half the visible height (m), ortho only
};

/// World -> camera (OpenGL convention: camera looks down -z).
Eigen::Matrix4f ViewMatrix(const Camera& cam);
/// Camera -> clip space for a viewport aspect ratio width / height.
Eigen::Matrix4f ProjectionMatrix(const Camera& cam, float aspect);
/// Projects p_W to pixel coordinates (origin top-left, x right, y down, pixel centres at
/// +0.5). Returns false if the point is behind the camera or outside the depth range.
bool ProjectToPixel(const Camera& cam, int width, int height, const Eigen::Vector3f& p_W,
                    Eigen::Vector2f* px);

/// Sun, sky and fog.
struct Lighting {
  Eigen::Vector3f sun_dir_W = Eigen::Vector3f(-0.42f, -0.36f, 0.83f).normalized();  ///< towards the sun
  Eigen::Vector3f sun_rgb = Eigen::Vector3f(1.0f, 0.95f, 0.85f);
  Eigen::Vector3f sky_ambient = Eigen::Vector3f(0.46f, 0.49f, 0.56f);
  Eigen::Vector3f ground_ambient = Eigen::Vector3f(0.26f, 0.24f, 0.20f);
  Eigen::Vector3f sky_zenith = Eigen::Vector3f(0.30f, 0.50f, 0.80f);
  Eigen::Vector3f sky_horizon = Eigen::Vector3f(0.78f, 0.84f, 0.90f);
  float fog_density = 0.012f;  ///< per metre (exp^2 fog towards sky_horizon)
  bool shadows = true;          ///< main view (the minimap is drawn without)
  Eigen::Vector3f shadow_center_W = Eigen::Vector3f::Zero();  ///< region the shadow map covers
  float shadow_radius = 30.0f;
};

/// A second view drawn into a screen rectangle (the top-down minimap).
struct Inset {
  bool enabled = false;
  Camera camera;
  Rect rect;  ///< pixels; rect.rgba is the background colour
};

/// Everything one frame shows.
struct Scene {
  int width = 640, height = 480;  ///< the viewport the overlay coordinates refer to
  std::vector<std::shared_ptr<const Mesh>> meshes;  ///< Instance::mesh indexes these
  std::vector<Instance> instances;
  std::vector<Polyline> lines;
  std::vector<Point> points;
  std::vector<Rect> rects;  ///< overlay, drawn before the text
  std::vector<Text> texts;
  Camera camera;
  Lighting lighting;
  Inset minimap;
  /// Where the HUD laid out the legend (w = 0: not drawn) and the top camera's scale bar
  /// (its bar alone: w pixels are `scale_bar_m` metres), for the layout's tests.
  Rect legend_box, scale_bar;
  float scale_bar_m = 0;
  Eigen::Vector4f clear_rgba = Eigen::Vector4f(0.78f, 0.84f, 0.90f, 1.0f);
  bool sky = true;  ///< draw the sky gradient behind everything

  /// Empties the lists and resets the meshes to the built-in ones.
  void Clear();
};

}  // namespace skystop::render
