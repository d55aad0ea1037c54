// `skystop shot`: renders one offscreen frame of a world with the vehicle hovering at the
// start pose, and writes it as a PNG. Needs no display (OSMesa).
#include "app/campaign.h"
#include "app/commands.h"
#include "app/io.h"
#include "engine/errors.h"
#include "engine/render/offscreen.h"
#include "engine/render/scene_builder.h"
#include "engine/render/video.h"
#include "engine/world.h"

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

namespace skystop::app {
namespace {

struct ShotOptions {
  std::string world, camera = "follow", size = "1280x720", out;
  float top_window = 0;
  uint64_t seed = 0;
  bool hud = true;
};

std::string DirOf(const std::string& path) {
  const size_t s = path.rfind('/');
  if (s == std::string::npos) return ".";
  return s == 0 ? "/" : path.substr(0, s);
}

int Shot(const ShotOptions& o) {
  try {
    const render::CameraMode mode = render::ParseCameraMode(o.camera, "--camera");
    int w = 0, h = 0;
    render::ParseVideoSize(o.size, &w, &h, "--size");
    const std::string dir = DirOf(o.out);
    if (o.out.empty() || o.out.back() == '/')
      throw InputError("--out: expected a PNG file name, got '" + o.out + "'");
    RequireExtension(o.out, "--out", ".png", "a PNG image");
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
      throw InputError(InputMessage(o.out, 0, "--out", "directory '" + dir + "' is missing or not writable"));
    if (const std::string bad = OutputTargetProblem(o.out); !bad.empty())
      throw InputError(InputMessage(o.out, 0, "--out", bad));
    const World world = LoadWorld(o.world, o.seed);

    render::FrameInput in = render::StartPose(world);
    render::SceneOptions so;
    so.width = w;
    so.height = h;
    so.hud = o.hud;
    so.minimap = o.hud;
    in.hud_lines.push_back(std::string("camera ") + render::ToString(mode) + "    seed " + std::to_string(o.seed));
    if (!(o.top_window >= 0 && o.top_window <= 1000))
      throw InputError("--top-window: expected metres in [0, 1000] (0: the whole arena), got " + std::to_string(o.top_window));
    const render::Camera cam = render::MakeCamera(mode, in, static_cast<float>(w) / static_cast<float>(h), o.top_window);
    render::Scene scene;
    render::BuildScene(in, cam, so, &scene);
    render::OffscreenRenderer renderer(w, h);
    renderer.Render(scene);

    ThrowIfInterrupted();
    renderer.SavePng(o.out);  // whole or not at all (WriteFileAtomic)
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop shot: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void RegisterShot(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<ShotOptions>();
  CLI::App* sub = root.add_subcommand("shot", "render one frame of a world (vehicle at the start pose) to a PNG");
  sub->add_option("--world", o->world, "built-in world name or world file")->required();
  sub->add_option("--camera", o->camera, "follow | close | fpv | fpv-level | top")->capture_default_str();
  sub->add_option("--top-window", o->top_window, "the top camera's window in metres round the start (0: the whole arena)")
      ->capture_default_str();
  sub->add_option("--size", o->size, "image size WxH (even, 16..7680)")->capture_default_str();
  sub->add_option("--seed", o->seed, "seed for procedural worlds")->check(SeedCheck())->capture_default_str();
  sub->add_option("--out", o->out, "output PNG file")->required();
  sub->add_flag("!--no-hud", o->hud, "leave out the text overlay and the minimap");
  sub->footer("Example: skystop shot --world warehouse --camera top --out warehouse.png");
  commands->push_back(Command{sub, [o] { return Shot(*o); }});
}

}  // namespace skystop::app
