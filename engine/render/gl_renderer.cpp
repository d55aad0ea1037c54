#include "engine/render/gl_renderer.h"

#include "engine/assets.h"
#include "engine/errors.h"

#include "engine/render/font.h"

#include <glad/gl.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace skystop::render {

std::string AssetsDir() { return skystop::AssetsDir(); }

namespace {

using Eigen::Matrix4f;
using Eigen::Vector3f;

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei count = 0;
  std::shared_ptr<const Mesh> keep;  // pins the address the cache is keyed by
};

// Per-instance attributes: model matrix (16), colour (4), material (4).
constexpr int kInstanceFloats = 24;
constexpr GLsizei kInstanceStride = kInstanceFloats * sizeof(float);

// A shader is an input file like any other: a missing or irregular one is bad input (exit 2)
// naming it, not an internal error.
std::string ReadText(const std::string& path) {
  try {
    return ReadInputFile(path, 1 << 20);
  } catch (const InputError& e) {
    throw InputError(std::string("renderer: shader: ") + e.what() + " (set SKYSTOP_ASSETS?)");
  }
}

Matrix4f LookAt(const Vector3f& eye, const Vector3f& target, const Vector3f& up) {
  Camera c;
  c.eye = eye;
  c.target = target;
  c.up = up;
  return ViewMatrix(c);
}

}  // namespace

struct GlRenderer::Impl {
  GladGLContext gl{};
  bool ready = false;
  GlRendererOptions opt;

  struct Program {
    GLuint id = 0;
    std::unordered_map<std::string, GLint> locs;
    GladGLContext* gl = nullptr;
    GLint U(const char* name) {
      auto it = locs.find(name);
      if (it != locs.end()) return it->second;
      const GLint l = gl->GetUniformLocation(id, name);
      locs.emplace(name, l);
      return l;
    }
  };
  Program shadow, sky, sky_dome, line, point, point_square, overlay;
  std::unordered_map<int, Program> mesh_variants;  // per (material, shadows, fog), linked on first use

  // Per-view state the mesh programs need (set on each program switch).
  struct ViewUniforms {
    Matrix4f vp, light_vp;
    Vector3f eye;
    float fog = 0;
    bool shadows = false;
  } view;

  Program& MeshProgram(int material, bool shadows, bool fog) {
    const int key = 4 * material + (shadows ? 1 : 0) + (fog ? 2 : 0);
    auto it = mesh_variants.find(key);
    if (it != mesh_variants.end()) return it->second;
    Program p = Link("mesh.vert", "mesh.frag", "",
                     "#define MATERIAL " + std::to_string(material) + "\n#define SHADOWS " +
                         (shadows ? "1" : "0") + "\n#define FOG " + (fog ? "1" : "0") + "\n");
    return mesh_variants.emplace(key, std::move(p)).first->second;
  }

  void UseMeshProgram(int material, const Lighting& L) {
    Program& m = MeshProgram(material, view.shadows, view.fog > 0.0f);
    gl.UseProgram(m.id);
    const Vector3f sun = L.sun_dir_W.normalized();
    gl.UniformMatrix4fv(m.U("u_viewproj"), 1, GL_FALSE, view.vp.data());
    gl.Uniform3fv(m.U("u_eye"), 1, view.eye.data());
    gl.Uniform3fv(m.U("u_sun_dir"), 1, sun.data());
    gl.Uniform3fv(m.U("u_sun_rgb"), 1, L.sun_rgb.data());
    gl.Uniform3fv(m.U("u_sky_amb"), 1, L.sky_ambient.data());
    gl.Uniform3fv(m.U("u_ground_amb"), 1, L.ground_ambient.data());
    gl.Uniform3fv(m.U("u_fog_rgb"), 1, L.sky_horizon.data());
    gl.Uniform1f(m.U("u_fog_density"), view.fog);
    gl.UniformMatrix4fv(m.U("u_light_vp"), 1, GL_FALSE, view.light_vp.data());
    gl.Uniform1i(m.U("u_shadow"), 0);
    gl.Uniform1i(m.U("u_noise"), 2);
    gl.Uniform1i(m.U("u_shadow_raw"), 3);
    gl.Uniform1f(m.U("u_shadow_size"), static_cast<float>(opt.shadow_map_size));
  }

  // Draws `items` run by run of equal material, each with its program variant.
  void DrawByMaterial(const Scene& scene, const std::vector<const Instance*>& items) {
    std::vector<const Instance*> run;
    size_t i = 0;
    while (i < items.size()) {
      size_t j = i;
      run.clear();
      while (j < items.size() && items[j]->material == items[i]->material) run.push_back(items[j++]);
      UseMeshProgram(static_cast<int>(items[i]->material), scene.lighting);
      DrawInstances(scene, run);
      i = j;
    }
  }

  GLuint instance_vbo = 0, line_vao = 0, line_vbo = 0, point_vao = 0, point_vbo = 0;
  GLuint overlay_vao = 0, overlay_vbo = 0, empty_vao = 0;
  GLuint shadow_fbo = 0, shadow_tex = 0, shadow_raw_sampler = 0;
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;
  int msaa_w = 0, msaa_h = 0;
  GLuint scaled_fbo = 0, scaled_color = 0, scaled_depth = 0;
  int scaled_w = 0, scaled_h = 0;
  uint64_t shadow_key = 0;  // hash of the light matrix and the casters the map holds (0: none)
  GLuint font_tex = 0, noise_tex = 0;
  FontAtlas font;
  std::unordered_map<const Mesh*, GpuMesh> meshes;
  std::vector<float> buf;
  std::vector<const Instance*> list;
  std::unordered_map<const Mesh*, Eigen::Vector4f> bounds;  // mesh-frame bounding sphere (centre, radius)

  // The mesh's bounding sphere (box centre, farthest vertex), cached per mesh.
  const Eigen::Vector4f& MeshBounds(const Mesh* m) {
    auto it = bounds.find(m);
    if (it != bounds.end()) return it->second;
    Vector3f lo = Vector3f::Constant(1e30f), hi = Vector3f::Constant(-1e30f);
    for (const Vector3f& p : m->positions) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Vector3f c = m->positions.empty() ? Vector3f::Zero() : Vector3f(0.5f * (lo + hi));
    float r = 0;
    for (const Vector3f& p : m->positions) r = std::max(r, (p - c).norm());
    return bounds.emplace(m, Eigen::Vector4f(c.x(), c.y(), c.z(), r)).first->second;
  }

  // Frustum culling: the six clip planes of VP (Gribb-Hartmann), normalised, tested against
  // each instance's bounding sphere. llvmpipe transforms every vertex it is given on the
  // calling thread, so what is not in view is not sent.
  struct Frustum {
    Eigen::Vector4f plane[6];
    explicit Frustum(const Matrix4f& VP) {
      for (int i = 0; i < 3; ++i) {
        plane[2 * i] = VP.row(3).transpose() + VP.row(i).transpose();
        plane[2 * i + 1] = VP.row(3).transpose() - VP.row(i).transpose();
      }
      for (auto& p : plane) p /= std::max(p.head<3>().norm(), 1e-12f);
    }
    bool Visible(const Vector3f& c, float r) const {
      for (const auto& p : plane)
        if (p.head<3>().dot(c) + p.w() < -r) return false;
      return true;
    }
  };

  bool InView(const Scene& scene, const Frustum& f, const Instance& in) {
    if (in.mesh < 0 || in.mesh >= static_cast<int>(scene.meshes.size()) || !scene.meshes[in.mesh]) return false;
    const Eigen::Vector4f& b = MeshBounds(scene.meshes[in.mesh].get());
    const Vector3f c = (in.model_W * Eigen::Vector4f(b.x(), b.y(), b.z(), 1.0f)).head<3>();
    const float scale = in.model_W.block<3, 3>(0, 0).colwise().norm().maxCoeff();
    return f.Visible(c, b.w() * scale);
  }

  GLuint Compile(GLenum type, const std::string& file, const std::string& defines = "") {
    std::string src = ReadText(opt.assets_dir + "/shaders/" + file);
    if (!defines.empty()) {  // after the #version line
      const size_t eol = src.find('\n');
      src.insert(eol == std::string::npos ? src.size() : eol + 1, defines);
    }
    const GLuint s = gl.CreateShader(type);
    const char* p = src.c_str();
    gl.ShaderSource(s, 1, &p, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[4096];
      gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
      throw std::runtime_error("renderer: shader " + file + " failed to compile:\n" + log);
    }
    return s;
  }

  Program Link(const std::string& vs, const std::string& fs, const std::string& gs = "",
               const std::string& fs_defines = "") {
    Program p;
    p.gl = &gl;
    p.id = gl.CreateProgram();
    std::vector<GLuint> shaders = {Compile(GL_VERTEX_SHADER, vs), Compile(GL_FRAGMENT_SHADER, fs, fs_defines)};
    if (!gs.empty()) shaders.push_back(Compile(GL_GEOMETRY_SHADER, gs));
    for (GLuint s : shaders) gl.AttachShader(p.id, s);
    gl.LinkProgram(p.id);
    for (GLuint s : shaders) gl.DeleteShader(s);
    GLint ok = 0;
    gl.GetProgramiv(p.id, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[4096];
      gl.GetProgramInfoLog(p.id, sizeof log, nullptr, log);
      throw std::runtime_error("renderer: program " + vs + "+" + fs + " failed to link:\n" + log);
    }
    return p;
  }

  GpuMesh& Upload(const std::shared_ptr<const Mesh>& m) {
    auto it = meshes.find(m.get());
    if (it != meshes.end()) return it->second;
    GpuMesh g;
    g.keep = m;
    g.count = static_cast<GLsizei>(m->indices.size());
    std::vector<float> v;
    v.reserve(m->positions.size() * 6);
    for (size_t i = 0; i < m->positions.size(); ++i) {
      const Vector3f& p = m->positions[i];
      const Vector3f n = i < m->normals.size() ? m->normals[i] : Vector3f::UnitZ();
      v.insert(v.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()});
    }
    gl.GenVertexArrays(1, &g.vao);
    gl.BindVertexArray(g.vao);
    gl.GenBuffers(1, &g.vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, g.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(), GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
    gl.GenBuffers(1, &g.ebo);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(m->indices.size() * sizeof(uint32_t)),
                  m->indices.data(), GL_STATIC_DRAW);
    for (GLuint a = 2; a <= 7; ++a) {
      gl.EnableVertexAttribArray(a);
      gl.VertexAttribDivisor(a, 1);
    }
    gl.BindVertexArray(0);
    return meshes.emplace(m.get(), std::move(g)).first->second;
  }

  // Draws `list` (runs of equal mesh are instanced together, order kept).
  void DrawInstances(const Scene& scene, const std::vector<const Instance*>& items) {
    if (items.empty()) return;
    buf.clear();
    buf.reserve(items.size() * kInstanceFloats);
    for (const Instance* in : items) {
      buf.insert(buf.end(), in->model_W.data(), in->model_W.data() + 16);
      buf.insert(buf.end(), in->rgba.data(), in->rgba.data() + 4);
      buf.insert(buf.end(), {static_cast<float>(in->material), 0.f, 0.f, 0.f});
    }
    gl.BindBuffer(GL_ARRAY_BUFFER, instance_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(buf.size() * sizeof(float)), buf.data(), GL_STREAM_DRAW);
    size_t i = 0;
    while (i < items.size()) {
      size_t j = i + 1;
      while (j < items.size() && items[j]->mesh == items[i]->mesh) ++j;
      const int id = items[i]->mesh;
      if (id >= 0 && id < static_cast<int>(scene.meshes.size()) && scene.meshes[id]) {
        GpuMesh& g = Upload(scene.meshes[id]);
        gl.BindVertexArray(g.vao);
        gl.BindBuffer(GL_ARRAY_BUFFER, instance_vbo);
        const size_t base = i * kInstanceStride;
        for (GLuint c = 0; c < 4; ++c)
          gl.VertexAttribPointer(2 + c, 4, GL_FLOAT, GL_FALSE, kInstanceStride,
                                 reinterpret_cast<void*>(base + c * 4 * sizeof(float)));
        gl.VertexAttribPointer(6, 4, GL_FLOAT, GL_FALSE, kInstanceStride, reinterpret_cast<void*>(base + 16 * sizeof(float)));
        gl.VertexAttribPointer(7, 4, GL_FLOAT, GL_FALSE, kInstanceStride, reinterpret_cast<void*>(base + 20 * sizeof(float)));
        gl.DrawElementsInstanced(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(j - i));
      }
      i = j;
    }
    gl.BindVertexArray(0);
  }

  Matrix4f LightViewProj(const Lighting& L) const {
    const Vector3f d = L.sun_dir_W.normalized();
    const float R = std::max(L.shadow_radius, 1.0f);
    const Vector3f up = std::abs(d.z()) > 0.99f ? Vector3f::UnitY() : Vector3f::UnitZ();
    Matrix4f V = LookAt(L.shadow_center_W + 2.0f * R * d, L.shadow_center_W, up);
    // Snap the centre to the texel grid so that shadows do not shimmer as the camera moves.
    const float texel = 2.0f * R / static_cast<float>(opt.shadow_map_size);
    const Eigen::Vector4f c = V * L.shadow_center_W.homogeneous();
    Matrix4f T = Matrix4f::Identity();
    T(0, 3) = std::round(c.x() / texel) * texel - c.x();
    T(1, 3) = std::round(c.y() / texel) * texel - c.y();
    Camera oc;
    oc.ortho = true;
    oc.ortho_half_height = R;
    oc.znear = 0.0f;
    oc.zfar = 4.0f * R;
    return ProjectionMatrix(oc, 1.0f) * T * V;
  }

  void EnsureMsaa(int w, int h) {
    if (msaa_fbo && msaa_w == w && msaa_h == h) return;
    if (!msaa_fbo) {
      gl.GenFramebuffers(1, &msaa_fbo);
      gl.GenRenderbuffers(1, &msaa_color);
      gl.GenRenderbuffers(1, &msaa_depth);
    }
    gl.BindRenderbuffer(GL_RENDERBUFFER, msaa_color);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, opt.samples, GL_RGBA8, w, h);
    gl.BindRenderbuffer(GL_RENDERBUFFER, msaa_depth);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, opt.samples, GL_DEPTH_COMPONENT24, w, h);
    gl.BindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("renderer: multisample framebuffer incomplete");
    msaa_w = w;
    msaa_h = h;
  }

  void EnsureScaled(int w, int h) {
    if (scaled_fbo && scaled_w == w && scaled_h == h) return;
    if (!scaled_fbo) {
      gl.GenFramebuffers(1, &scaled_fbo);
      gl.GenRenderbuffers(1, &scaled_color);
      gl.GenRenderbuffers(1, &scaled_depth);
    }
    gl.BindRenderbuffer(GL_RENDERBUFFER, scaled_color);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    gl.BindRenderbuffer(GL_RENDERBUFFER, scaled_depth);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    gl.BindFramebuffer(GL_FRAMEBUFFER, scaled_fbo);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, scaled_color);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, scaled_depth);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("renderer: scaled framebuffer incomplete");
    scaled_w = w;
    scaled_h = h;
  }

  void DrawView(const Scene& scene, const Camera& cam, int vx, int vy, int vw, int vh, uint8_t layer,
                bool draw_sky, float fog, bool shadows, const Matrix4f& light_vp) {
    // Long (122 lines) because: one view's GL state and draw calls in submission order (sky, solids,
    // instances, sprites, lines, discs), sharing the view's matrices.
    gl.Viewport(vx, vy, vw, vh);
    const float aspect = static_cast<float>(vw) / static_cast<float>(std::max(vh, 1));
    const Matrix4f P = ProjectionMatrix(cam, aspect);
    const Matrix4f VP = P * ViewMatrix(cam);
    const Lighting& L = scene.lighting;
    const Vector3f sun = L.sun_dir_W.normalized();
    (void)fog;

    // Opaque meshes, grouped by material (program variant) and mesh.
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LEQUAL);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_BLEND);
    view.vp = VP;
    view.light_vp = light_vp;
    view.eye = cam.eye;
    view.fog = fog;
    view.shadows = shadows;
    gl.ActiveTexture(GL_TEXTURE3);
    gl.BindTexture(GL_TEXTURE_2D, shadow_tex);
    gl.BindSampler(3, shadow_raw_sampler);
    gl.ActiveTexture(GL_TEXTURE2);
    gl.BindTexture(GL_TEXTURE_2D, noise_tex);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, shadow_tex);
    const Frustum frustum(VP);
    list.clear();
    for (const Instance& in : scene.instances)
      if ((in.layers & layer) && in.rgba.w() >= 0.999f && InView(scene, frustum, in)) list.push_back(&in);
    // Within a group, near to far: early depth rejection skips hidden fragments.
    auto dist2 = [&](const Instance* in) { return (in->model_W.block<3, 1>(0, 3) - cam.eye).squaredNorm(); };
    std::sort(list.begin(), list.end(), [&](const Instance* a, const Instance* b) {
      if (a->material != b->material) return a->material < b->material;
      if (a->mesh != b->mesh) return a->mesh < b->mesh;
      const float da = dist2(a), db = dist2(b);
      return da != db ? da < db : a < b;
    });
    gl.Enable(GL_CULL_FACE);  // closed meshes; the built-ins wind counter-clockwise outside
    gl.CullFace(GL_BACK);
    DrawByMaterial(scene, list);
    gl.Disable(GL_CULL_FACE);

    // Opaque square sprites (map voxels) with a shader that never discards, so that they
    // are depth-tested early and hide what is behind them like the meshes do.
    buf.clear();
    for (const Point& p : scene.points)
      if ((p.layers & layer) && p.shape == PointShape::kSquare) AppendPoint(p);
    DrawPoints(point_square, VP, P, vh);

    // Sky behind everything.
    if (draw_sky) {
      gl.Enable(GL_DEPTH_TEST);  // only where no geometry was drawn (depth still 1)
      gl.DepthMask(GL_FALSE);
      Program& p = cam.ortho ? sky : sky_dome;
      gl.UseProgram(p.id);
      if (cam.ortho) {
        const Matrix4f inv = VP.inverse();
        gl.UniformMatrix4fv(p.U("u_inv_viewproj"), 1, GL_FALSE, inv.data());
      } else {
        gl.UniformMatrix4fv(p.U("u_viewproj"), 1, GL_FALSE, VP.data());
      }
      gl.Uniform3fv(p.U("u_zenith"), 1, L.sky_zenith.data());
      gl.Uniform3fv(p.U("u_horizon"), 1, L.sky_horizon.data());
      gl.Uniform3fv(p.U("u_sun_dir"), 1, sun.data());
      gl.Uniform3fv(p.U("u_sun_rgb"), 1, L.sun_rgb.data());
      gl.BindVertexArray(empty_vao);
      gl.DrawArrays(GL_TRIANGLES, 0, cam.ortho ? 3 : 7 * 32 * 6);
      gl.DepthMask(GL_TRUE);
    }


    // Lines.
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    buf.clear();
    std::vector<std::pair<GLint, GLsizei>> ranges;
    std::vector<const Polyline*> pls;
    for (const Polyline& pl : scene.lines) {
      if (!(pl.layers & layer) || pl.points_W.size() < 2) continue;
      ranges.emplace_back(static_cast<GLint>(buf.size() / 3), static_cast<GLsizei>(pl.points_W.size()));
      pls.push_back(&pl);
      for (const Vector3f& p : pl.points_W) buf.insert(buf.end(), {p.x(), p.y(), p.z()});
    }
    if (!pls.empty()) {
      gl.UseProgram(line.id);
      gl.UniformMatrix4fv(line.U("u_viewproj"), 1, GL_FALSE, VP.data());
      gl.Uniform2f(line.U("u_viewport"), static_cast<float>(vw), static_cast<float>(vh));
      gl.BindVertexArray(line_vao);
      gl.BindBuffer(GL_ARRAY_BUFFER, line_vbo);
      gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(buf.size() * sizeof(float)), buf.data(), GL_STREAM_DRAW);
      for (size_t i = 0; i < pls.size(); ++i) {
        if (pls[i]->depth_test) gl.Enable(GL_DEPTH_TEST);
        else gl.Disable(GL_DEPTH_TEST);
        gl.Uniform4fv(line.U("u_rgba"), 1, pls[i]->rgba.data());
        gl.Uniform1f(line.U("u_width"), pls[i]->width_px);
        gl.DrawArrays(GL_LINE_STRIP, ranges[i].first, ranges[i].second);
      }
      gl.Enable(GL_DEPTH_TEST);
    }

    // Marker points (blended, shaped by discarding).
    buf.clear();
    for (const Point& p : scene.points)
      if ((p.layers & layer) && p.shape != PointShape::kSquare) AppendPoint(p);
    DrawPoints(point, VP, P, vh);

    // Transparent meshes, back to front, without depth writes.
    list.clear();
    for (const Instance& in : scene.instances)
      if ((in.layers & layer) && in.rgba.w() < 0.999f && InView(scene, frustum, in)) list.push_back(&in);
    if (!list.empty()) {
      auto depth = [&](const Instance* in) {
        return (in->model_W.block<3, 1>(0, 3) - cam.eye).squaredNorm();
      };
      std::stable_sort(list.begin(), list.end(), [&](const Instance* a, const Instance* b) { return depth(a) > depth(b); });
      gl.DepthMask(GL_FALSE);
      DrawByMaterial(scene, list);
      gl.DepthMask(GL_TRUE);
    }
    gl.Disable(GL_BLEND);
  }

  void AppendPoint(const Point& p) {
    buf.insert(buf.end(), {p.p_W.x(), p.p_W.y(), p.p_W.z(), p.rgba.x(), p.rgba.y(), p.rgba.z(), p.rgba.w(),
                           p.size_m, static_cast<float>(p.shape)});
  }

  // Draws the points appended to buf with program `prog`.
  void DrawPoints(Program& prog, const Matrix4f& VP, const Matrix4f& P, int vh) {
    if (buf.empty()) return;
    gl.UseProgram(prog.id);
    gl.UniformMatrix4fv(prog.U("u_viewproj"), 1, GL_FALSE, VP.data());
    gl.Uniform1f(prog.U("u_focal_px"), P(1, 1) * 0.5f * static_cast<float>(vh));
    gl.BindVertexArray(point_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, point_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(buf.size() * sizeof(float)), buf.data(), GL_STREAM_DRAW);
    gl.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(buf.size() / 9));
  }

  void DrawOverlay(const Scene& scene, int w, int h) {
    buf.clear();
    auto quad = [&](float x0, float y0, float x1, float y1, float s0, float t0, float s1, float t1,
                    const Eigen::Vector4f& c) {
      const float v[6][4] = {{x0, y0, s0, t0}, {x1, y0, s1, t0}, {x1, y1, s1, t1},
                             {x0, y0, s0, t0}, {x1, y1, s1, t1}, {x0, y1, s0, t1}};
      for (const auto& q : v) buf.insert(buf.end(), {q[0], q[1], q[2], q[3], c.x(), c.y(), c.z(), c.w()});
    };
    const float wu = font.white_u(), wv = font.white_v();
    for (const Rect& r : scene.rects) quad(r.x, r.y, r.x + r.w, r.y + r.h, wu, wv, wu, wv, r.rgba);
    for (const Text& t : scene.texts) {
      if (t.shadow) {
        const float o = std::max(1.0f, t.size_px / 16.0f);
        const Eigen::Vector4f sc(0, 0, 0, 0.75f * t.rgba.w());
        font.Layout(t.text, t.x + o, t.y + o, t.size_px,
                    [&](const FontAtlas::Quad& q) { quad(q.x0, q.y0, q.x1, q.y1, q.s0, q.t0, q.s1, q.t1, sc); });
      }
      font.Layout(t.text, t.x, t.y, t.size_px,
                  [&](const FontAtlas::Quad& q) { quad(q.x0, q.y0, q.x1, q.y1, q.s0, q.t0, q.s1, q.t1, t.rgba); });
    }
    if (buf.empty()) return;
    gl.Viewport(0, 0, w, h);
    gl.Disable(GL_DEPTH_TEST);
    gl.DepthMask(GL_FALSE);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl.UseProgram(overlay.id);
    gl.Uniform2f(overlay.U("u_screen"), static_cast<float>(w), static_cast<float>(h));
    gl.Uniform1i(overlay.U("u_atlas"), 1);
    gl.ActiveTexture(GL_TEXTURE1);
    gl.BindTexture(GL_TEXTURE_2D, font_tex);
    gl.BindVertexArray(overlay_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, overlay_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(buf.size() * sizeof(float)), buf.data(), GL_STREAM_DRAW);
    gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(buf.size() / 8));
    gl.ActiveTexture(GL_TEXTURE0);
    gl.Disable(GL_BLEND);
    gl.DepthMask(GL_TRUE);
  }
};

GlRenderer::GlRenderer() : impl_(std::make_unique<Impl>()) {}
GlRenderer::~GlRenderer() = default;

void GlRenderer::Init(GlProcLoader load, const GlRendererOptions& options) {
  // Long (136 lines) because: a straight sequence of GL set-up (programs, buffers, meshes, shadow
  // target) in the order GL needs it, each step a few calls.
  Impl& I = *impl_;
  I.opt = options;
  if (I.opt.assets_dir.empty()) I.opt.assets_dir = AssetsDir();
  if (I.opt.font_path.empty()) I.opt.font_path = DefaultFontPath();
  I.opt.shadow_map_size = std::clamp(I.opt.shadow_map_size, 256, 8192);
  const int version = gladLoadGLContextUserPtr(
      &I.gl,
      [](void* user, const char* name) -> GLADapiproc {
        return reinterpret_cast<GLADapiproc>(reinterpret_cast<GlProcLoader>(user)(name));
      },
      reinterpret_cast<void*>(load));
  if (version == 0 || GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 33)
    throw std::runtime_error("renderer: an OpenGL 3.3 core context is required");
  GladGLContext& gl = I.gl;

  for (int m = 0; m <= static_cast<int>(Material::kRotor); ++m) {
    for (int v = 0; v < 4; ++v) I.MeshProgram(m, v & 1, v & 2);
  }
  I.shadow = I.Link("shadow.vert", "shadow.frag");
  I.sky = I.Link("sky.vert", "sky.frag");
  I.sky_dome = I.Link("sky_dome.vert", "sky.frag");
  I.line = I.Link("line.vert", "line.frag", "line.geom");
  I.point = I.Link("point.vert", "point.frag");
  I.point_square = I.Link("point.vert", "point.frag", "", "#define SQUARE 1\n");
  I.overlay = I.Link("overlay.vert", "overlay.frag");

  gl.GenBuffers(1, &I.instance_vbo);
  gl.GenVertexArrays(1, &I.empty_vao);

  gl.GenVertexArrays(1, &I.line_vao);
  gl.BindVertexArray(I.line_vao);
  gl.GenBuffers(1, &I.line_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, I.line_vbo);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);

  gl.GenVertexArrays(1, &I.point_vao);
  gl.BindVertexArray(I.point_vao);
  gl.GenBuffers(1, &I.point_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, I.point_vbo);
  const GLsizei ps = 9 * sizeof(float);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, ps, nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, ps, reinterpret_cast<void*>(3 * sizeof(float)));
  gl.EnableVertexAttribArray(2);
  gl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, ps, reinterpret_cast<void*>(7 * sizeof(float)));

  gl.GenVertexArrays(1, &I.overlay_vao);
  gl.BindVertexArray(I.overlay_vao);
  gl.GenBuffers(1, &I.overlay_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, I.overlay_vbo);
  const GLsizei os = 8 * sizeof(float);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, os, nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, os, reinterpret_cast<void*>(2 * sizeof(float)));
  gl.EnableVertexAttribArray(2);
  gl.VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, os, reinterpret_cast<void*>(4 * sizeof(float)));
  gl.BindVertexArray(0);

  // Shadow map: depth texture with hardware comparison (bilinear PCF).
  gl.GenTextures(1, &I.shadow_tex);
  gl.BindTexture(GL_TEXTURE_2D, I.shadow_tex);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, I.opt.shadow_map_size, I.opt.shadow_map_size, 0,
                GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, nullptr);
  const GLint shadow_filter = GL_LINEAR;
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, shadow_filter);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, shadow_filter);
  // Outside the map's square the border depth (the far plane) leaves every receiver lit.
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
  const float border[4] = {1.0f, 1.0f, 1.0f, 1.0f};
  gl.TexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  // The same depth texture read raw (texelFetch, compare done in the shader): on llvmpipe a
  // filtered comparison lookup costs as much as all the rest of the ground's shading.
  gl.GenSamplers(1, &I.shadow_raw_sampler);
  gl.SamplerParameteri(I.shadow_raw_sampler, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.SamplerParameteri(I.shadow_raw_sampler, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl.SamplerParameteri(I.shadow_raw_sampler, GL_TEXTURE_COMPARE_MODE, GL_NONE);
  gl.GenFramebuffers(1, &I.shadow_fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, I.shadow_fbo);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, I.shadow_tex, 0);
  gl.DrawBuffer(GL_NONE);
  gl.ReadBuffer(GL_NONE);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: shadow framebuffer incomplete");
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);

  // Font atlas (text is skipped, with one warning, if the font is missing).
  if (!I.font.Load(I.opt.font_path)) {
    std::fprintf(stderr, "skystop: warning: cannot load HUD font '%s'; text not drawn\n", I.opt.font_path.c_str());
    std::vector<unsigned char> white(16, 255);
    gl.GenTextures(1, &I.font_tex);
    gl.BindTexture(GL_TEXTURE_2D, I.font_tex);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, 4, 4, 0, GL_RED, GL_UNSIGNED_BYTE, white.data());
  } else {
    gl.GenTextures(1, &I.font_tex);
    gl.BindTexture(GL_TEXTURE_2D, I.font_tex);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, I.font.width(), I.font.height(), 0, GL_RED, GL_UNSIGNED_BYTE,
                  I.font.pixels().data());
  }
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);

  // Noise texture for the procedural materials (fixed LCG: the same on every run).
  {
    std::vector<unsigned char> noise(256 * 256);
    uint32_t x = 12345u;
    for (auto& v : noise) {
      x = x * 1664525u + 1013904223u;
      v = static_cast<unsigned char>(x >> 24);
    }
    gl.GenTextures(1, &I.noise_tex);
    gl.BindTexture(GL_TEXTURE_2D, I.noise_tex);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, 256, 256, 0, GL_RED, GL_UNSIGNED_BYTE, noise.data());
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  }
  gl.Enable(GL_PROGRAM_POINT_SIZE);
  if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) {
    char m[64];
    std::snprintf(m, sizeof m, "renderer: GL error 0x%x during init", e);
    throw std::runtime_error(m);
  }
  I.ready = true;
}

void GlRenderer::Render(const Scene& scene, int width, int height, unsigned fbo) {
  // Long (93 lines) because: a frame's passes in GL order (shadow map, main view, minimap, overlay
  // text), each a few calls over shared state.
  Impl& I = *impl_;
  if (!I.ready) throw std::runtime_error("renderer: Render before Init");
  GladGLContext& gl = I.gl;
  const Matrix4f light_vp = I.LightViewProj(scene.lighting);

  // 1. Shadow map from the sun, redrawn only when the light matrix or a caster changed (a
  //    static arena keeps its map while the camera moves within a shadow-grid cell).
  if (scene.lighting.shadows) {
    I.list.clear();
    for (const Instance& in : scene.instances)
      if (in.cast_shadow && in.rgba.w() >= 0.5f) I.list.push_back(&in);
    uint64_t key = 1469598103934665603ull;
    auto mix = [&key](const void* p, size_t n) {
      const auto* b = static_cast<const unsigned char*>(p);
      for (size_t i = 0; i < n; ++i) key = (key ^ b[i]) * 1099511628211ull;
    };
    mix(light_vp.data(), sizeof(float) * 16);
    for (const Instance* in : I.list) {
      mix(in->model_W.data(), sizeof(float) * 16);
      mix(&in->mesh, sizeof in->mesh);
      const Mesh* m = in->mesh >= 0 && in->mesh < static_cast<int>(scene.meshes.size()) ? scene.meshes[in->mesh].get() : nullptr;
      mix(&m, sizeof m);
    }
    if (key == 0) key = 1;
    if (key != I.shadow_key) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, I.shadow_fbo);
      gl.Viewport(0, 0, I.opt.shadow_map_size, I.opt.shadow_map_size);
      gl.Disable(GL_SCISSOR_TEST);
      gl.Enable(GL_DEPTH_TEST);
      gl.DepthMask(GL_TRUE);
      gl.Clear(GL_DEPTH_BUFFER_BIT);
      gl.Enable(GL_POLYGON_OFFSET_FILL);
      gl.PolygonOffset(1.5f, 3.0f);
      gl.UseProgram(I.shadow.id);
      gl.UniformMatrix4fv(I.shadow.U("u_light_vp"), 1, GL_FALSE, light_vp.data());
      std::stable_sort(I.list.begin(), I.list.end(), [](const Instance* a, const Instance* b) { return a->mesh < b->mesh; });
      I.DrawInstances(scene, I.list);
      gl.Disable(GL_POLYGON_OFFSET_FILL);
      I.shadow_key = key;
    }
  }

  // 2. Main view (into the multisample or the scaled buffer when enabled), minimap, overlay.
  const float scale = std::clamp(I.opt.render_scale, 0.25f, 1.0f);
  const bool scaled = scale < 0.999f;
  const bool msaa = !scaled && I.opt.samples > 1;
  const int vw_full = width, vh_full = height;
  const int sw = scaled ? std::max(1, static_cast<int>(std::lround(width * scale))) : width;
  const int sh = scaled ? std::max(1, static_cast<int>(std::lround(height * scale))) : height;
  if (msaa) I.EnsureMsaa(width, height);
  if (scaled) I.EnsureScaled(sw, sh);
  gl.BindFramebuffer(GL_FRAMEBUFFER, msaa ? I.msaa_fbo : (scaled ? I.scaled_fbo : fbo));
  gl.Viewport(0, 0, sw, sh);
  gl.Disable(GL_SCISSOR_TEST);
  gl.ClearColor(scene.clear_rgba.x(), scene.clear_rgba.y(), scene.clear_rgba.z(), scene.clear_rgba.w());
  gl.DepthMask(GL_TRUE);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  I.DrawView(scene, scene.camera, 0, 0, sw, sh, kLayerMain, scene.sky, scene.lighting.fog_density,
             scene.lighting.shadows, light_vp);

  if (scene.minimap.enabled) {
    const Rect& r = scene.minimap.rect;  // in full-resolution pixels
    const float k = static_cast<float>(sw) / static_cast<float>(vw_full);
    const int vx = static_cast<int>(std::lround(r.x * k)), vw = static_cast<int>(std::lround(r.w * k));
    const int vh = static_cast<int>(std::lround(r.h * k));
    const int vy = sh - static_cast<int>(std::lround(r.y * k)) - vh;
    if (vw > 0 && vh > 0) {
      gl.Enable(GL_SCISSOR_TEST);
      gl.Scissor(vx, vy, vw, vh);
      gl.ClearColor(r.rgba.x(), r.rgba.y(), r.rgba.z(), 1.0f);
      gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      I.DrawView(scene, scene.minimap.camera, vx, vy, vw, vh, kLayerMinimap, false, 0.0f, false, light_vp);
      gl.Disable(GL_SCISSOR_TEST);
    }
  }
  if (scaled) {
    // Stretch the world to the target, then the HUD at full resolution.
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, I.scaled_fbo);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    gl.BlitFramebuffer(0, 0, sw, sh, 0, 0, vw_full, vh_full, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.Viewport(0, 0, width, height);
  }
  I.DrawOverlay(scene, width, height);

  if (msaa) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, I.msaa_fbo);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    gl.BlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
}

void GlRenderer::ReadRgb(int width, int height, uint8_t* rgb, unsigned fbo) {
  Impl& I = *impl_;
  GladGLContext& gl = I.gl;
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, rgb);
  // GL rows are bottom-up: flip in place.
  const size_t row = static_cast<size_t>(width) * 3;
  std::vector<uint8_t> tmp(row);
  for (int y = 0; y < height / 2; ++y) {
    uint8_t* a = rgb + row * y;
    uint8_t* b = rgb + row * (height - 1 - y);
    std::copy(a, a + row, tmp.data());
    std::copy(b, b + row, a);
    std::copy(tmp.data(), tmp.data() + row, b);
  }
}

void GlRenderer::Shutdown() {
  Impl& I = *impl_;
  if (!I.ready) return;
  GladGLContext& gl = I.gl;
  for (auto& [k, g] : I.meshes) {
    gl.DeleteVertexArrays(1, &g.vao);
    gl.DeleteBuffers(1, &g.vbo);
    gl.DeleteBuffers(1, &g.ebo);
  }
  I.meshes.clear();
  for (auto& [k, p] : I.mesh_variants) gl.DeleteProgram(p.id);
  I.mesh_variants.clear();
  for (auto* p : {&I.shadow, &I.sky, &I.line, &I.point, &I.overlay}) gl.DeleteProgram(p->id);
  const GLuint bufs[] = {I.instance_vbo, I.line_vbo, I.point_vbo, I.overlay_vbo};
  gl.DeleteBuffers(4, bufs);
  const GLuint vaos[] = {I.line_vao, I.point_vao, I.overlay_vao, I.empty_vao};
  gl.DeleteVertexArrays(4, vaos);
  const GLuint texs[] = {I.shadow_tex, I.font_tex, I.noise_tex};
  gl.DeleteTextures(3, texs);
  gl.DeleteFramebuffers(1, &I.shadow_fbo);
  if (I.msaa_fbo) {
    gl.DeleteFramebuffers(1, &I.msaa_fbo);
    const GLuint rbs[] = {I.msaa_color, I.msaa_depth};
    gl.DeleteRenderbuffers(2, rbs);
  }
  if (I.scaled_fbo) {
    gl.DeleteFramebuffers(1, &I.scaled_fbo);
    const GLuint rbs[] = {I.scaled_color, I.scaled_depth};
    gl.DeleteRenderbuffers(2, rbs);
  }
  I.ready = false;
}

std::string GlRenderer::Description() const {
  const Impl& I = *impl_;
  if (!I.ready) return "(not initialised)";
  auto s = [&](GLenum e) {
    const GLubyte* p = I.gl.GetString(e);
    return p ? std::string(reinterpret_cast<const char*>(p)) : std::string("?");
  };
  return s(GL_RENDERER) + " / " + s(GL_VERSION);
}

}  // namespace skystop::render
