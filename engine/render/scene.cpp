#include "engine/render/scene.h"

#include <Eigen/Geometry>

#include <cmath>

namespace skystop::render {
namespace {

constexpr float kPi = 3.14159265358979f;

void AddQuad(Mesh* m, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
             const Eigen::Vector3f& d, const Eigen::Vector3f& n) {
  const uint32_t i0 = static_cast<uint32_t>(m->positions.size());
  for (const auto* p : {&a, &b, &c, &d}) {
    m->positions.push_back(*p);
    m->normals.push_back(n);
  }
  m->indices.insert(m->indices.end(), {i0, i0 + 1, i0 + 2, i0, i0 + 2, i0 + 3});
}

std::shared_ptr<const Mesh> MakeCube() {
  auto m = std::make_shared<Mesh>();
  m->name = "cube";
  for (int axis = 0; axis < 3; ++axis) {
    for (int s = -1; s <= 1; s += 2) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = static_cast<float>(s);
      const Eigen::Vector3f u = Eigen::Vector3f::Unit((axis + 1) % 3) * 0.5f;
      const Eigen::Vector3f v = Eigen::Vector3f::Unit((axis + 2) % 3) * 0.5f;
      const Eigen::Vector3f c = n * 0.5f;
      if (s > 0) AddQuad(m.get(), c - u - v, c + u - v, c + u + v, c - u + v, n);
      else AddQuad(m.get(), c - u - v, c - u + v, c + u + v, c + u - v, n);
    }
  }
  return m;
}

std::shared_ptr<const Mesh> MakeCylinder(int seg) {
  auto m = std::make_shared<Mesh>();
  m->name = "cylinder";
  // Side: seg + 1 columns so the seam has its own vertices.
  for (int i = 0; i <= seg; ++i) {
    const float a = 2 * kPi * i / seg;
    const Eigen::Vector3f n(std::cos(a), std::sin(a), 0);
    m->positions.push_back(Eigen::Vector3f(n.x(), n.y(), 0));
    m->normals.push_back(n);
    m->positions.push_back(Eigen::Vector3f(n.x(), n.y(), 1));
    m->normals.push_back(n);
  }
  for (uint32_t i = 0; i < static_cast<uint32_t>(seg); ++i) {
    const uint32_t a = 2 * i, b = 2 * i + 1, c = 2 * i + 2, d = 2 * i + 3;
    m->indices.insert(m->indices.end(), {a, c, d, a, d, b});
  }
  // Caps.
  for (int cap = 0; cap < 2; ++cap) {
    const float z = static_cast<float>(cap);
    const Eigen::Vector3f n(0, 0, cap ? 1.f : -1.f);
    const uint32_t c0 = static_cast<uint32_t>(m->positions.size());
    m->positions.push_back(Eigen::Vector3f(0, 0, z));
    m->normals.push_back(n);
    for (int i = 0; i < seg; ++i) {
      const float a = 2 * kPi * i / seg;
      m->positions.push_back(Eigen::Vector3f(std::cos(a), std::sin(a), z));
      m->normals.push_back(n);
    }
    for (uint32_t i = 0; i < static_cast<uint32_t>(seg); ++i) {
      const uint32_t a = c0 + 1 + i, b = c0 + 1 + (i + 1) % seg;
      if (cap) m->indices.insert(m->indices.end(), {c0, a, b});
      else m->indices.insert(m->indices.end(), {c0, b, a});
    }
  }
  return m;
}

std::shared_ptr<const Mesh> MakeSphere(int rings, int seg) {
  auto m = std::make_shared<Mesh>();
  m->name = "sphere";
  for (int r = 0; r <= rings; ++r) {
    const float th = kPi * r / rings;
    for (int s = 0; s <= seg; ++s) {
      const float ph = 2 * kPi * s / seg;
      const Eigen::Vector3f n(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      m->positions.push_back(n);
      m->normals.push_back(n);
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < seg; ++s) {
      const uint32_t a = r * (seg + 1) + s, b = a + 1, c = a + (seg + 1), d = c + 1;
      m->indices.insert(m->indices.end(), {a, c, d, a, d, b});
    }
  }
  return m;
}

std::shared_ptr<const Mesh> MakeDisc(int seg) {
  auto m = std::make_shared<Mesh>();
  m->name = "disc";
  m->positions.push_back(Eigen::Vector3f::Zero());
  m->normals.push_back(Eigen::Vector3f::UnitZ());
  for (int i = 0; i < seg; ++i) {
    const float a = 2 * kPi * i / seg;
    m->positions.push_back(Eigen::Vector3f(std::cos(a), std::sin(a), 0));
    m->normals.push_back(Eigen::Vector3f::UnitZ());
  }
  for (uint32_t i = 0; i < static_cast<uint32_t>(seg); ++i)
    m->indices.insert(m->indices.end(), {0u, 1 + i, 1 + (i + 1) % seg});
  return m;
}

std::shared_ptr<const Mesh> MakeCone(int seg) {
  auto m = std::make_shared<Mesh>();
  m->name = "cone";
  const float k = 1.0f / std::sqrt(2.0f);
  for (int i = 0; i < seg; ++i) {
    const float a0 = 2 * kPi * i / seg, a1 = 2 * kPi * (i + 1) / seg, am = 0.5f * (a0 + a1);
    const uint32_t b = static_cast<uint32_t>(m->positions.size());
    m->positions.push_back(Eigen::Vector3f(std::cos(a0), std::sin(a0), 0));
    m->normals.push_back(Eigen::Vector3f(std::cos(a0) * k, std::sin(a0) * k, k));
    m->positions.push_back(Eigen::Vector3f(std::cos(a1), std::sin(a1), 0));
    m->normals.push_back(Eigen::Vector3f(std::cos(a1) * k, std::sin(a1) * k, k));
    m->positions.push_back(Eigen::Vector3f(0, 0, 1));
    m->normals.push_back(Eigen::Vector3f(std::cos(am) * k, std::sin(am) * k, k));
    m->indices.insert(m->indices.end(), {b, b + 1, b + 2});
  }
  const uint32_t c0 = static_cast<uint32_t>(m->positions.size());
  m->positions.push_back(Eigen::Vector3f::Zero());
  m->normals.push_back(-Eigen::Vector3f::UnitZ());
  for (int i = 0; i < seg; ++i) {
    const float a = 2 * kPi * i / seg;
    m->positions.push_back(Eigen::Vector3f(std::cos(a), std::sin(a), 0));
    m->normals.push_back(-Eigen::Vector3f::UnitZ());
  }
  for (uint32_t i = 0; i < static_cast<uint32_t>(seg); ++i)
    m->indices.insert(m->indices.end(), {c0, c0 + 1 + (i + 1) % seg, c0 + 1 + i});
  return m;
}

std::shared_ptr<const Mesh> MakeGround() {
  auto m = std::make_shared<Mesh>();
  m->name = "ground";
  AddQuad(m.get(), {-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0},
          Eigen::Vector3f::UnitZ());
  return m;
}

}  // namespace

const std::vector<std::shared_ptr<const Mesh>>& BuiltinMeshes() {
  static const std::vector<std::shared_ptr<const Mesh>> meshes = {
      MakeCube(), MakeCylinder(24), MakeSphere(16, 32), MakeDisc(32), MakeCone(24), MakeGround()};
  return meshes;
}

void Scene::Clear() {
  meshes = BuiltinMeshes();
  instances.clear();
  lines.clear();
  points.clear();
  rects.clear();
  texts.clear();
  minimap = Inset{};
  legend_box = Rect{0, 0, 0, 0};
  scale_bar = Rect{0, 0, 0, 0};
  scale_bar_m = 0;
}

Eigen::Matrix4f ViewMatrix(const Camera& cam) {
  const Eigen::Vector3f f = (cam.target - cam.eye).normalized();
  Eigen::Vector3f s = f.cross(cam.up);
  if (s.squaredNorm() < 1e-12f) s = f.cross(Eigen::Vector3f::UnitY());
  s.normalize();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f v = Eigen::Matrix4f::Identity();
  v.block<1, 3>(0, 0) = s.transpose();
  v.block<1, 3>(1, 0) = u.transpose();
  v.block<1, 3>(2, 0) = -f.transpose();
  v(0, 3) = -s.dot(cam.eye);
  v(1, 3) = -u.dot(cam.eye);
  v(2, 3) = f.dot(cam.eye);
  return v;
}

Eigen::Matrix4f ProjectionMatrix(const Camera& cam, float aspect) {
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  const float n = cam.znear, f = cam.zfar;
  if (cam.ortho) {
    const float t = cam.ortho_half_height, r = t * aspect;
    p(0, 0) = 1 / r;
    p(1, 1) = 1 / t;
    p(2, 2) = -2 / (f - n);
    p(2, 3) = -(f + n) / (f - n);
    p(3, 3) = 1;
  } else {
    const float t = 1.0f / std::tan(0.5f * cam.fovy);
    p(0, 0) = t / aspect;
    p(1, 1) = t;
    p(2, 2) = -(f + n) / (f - n);
    p(2, 3) = -2 * f * n / (f - n);
    p(3, 2) = -1;
  }
  return p;
}

bool ProjectToPixel(const Camera& cam, int width, int height, const Eigen::Vector3f& p_W,
                    Eigen::Vector2f* px) {
  const Eigen::Matrix4f vp =
      ProjectionMatrix(cam, static_cast<float>(width) / static_cast<float>(height)) * ViewMatrix(cam);
  const Eigen::Vector4f c = vp * p_W.homogeneous();
  if (c.w() <= 0) return false;
  const Eigen::Vector3f ndc = c.head<3>() / c.w();
  if (ndc.z() < -1 || ndc.z() > 1) return false;
  *px = Eigen::Vector2f((ndc.x() * 0.5f + 0.5f) * width, (0.5f - ndc.y() * 0.5f) * height);
  return true;
}

}  // namespace skystop::render
