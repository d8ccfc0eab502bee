// The 3D view's renderer: meshes, one shader source specialised into four programs (lit object,
// ground, shadow, sky), the robot's parts in each body's frame, and multisampled off-screen
// targets.
//
// [SECTION] Shaders
// [SECTION] Meshes
// [SECTION] Camera and projection
// [SECTION] Robot parts
// [SECTION] SceneRenderer
#include "felis/ui/scene.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "felis/geometry.hpp"
#include "gl_api.hpp"

namespace felis::ui {
namespace {

// [SECTION] Shaders

constexpr const char* kVertexShader = R"(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat4 u_normal;
uniform mat4 u_pre;
uniform mat4 u_view_projection;
uniform mat4 u_inverse_view_projection;
out vec3 v_world;
out vec3 v_normal;
out vec4 v_local;
out vec2 v_screen;
void main() {
  if (kMode == 3) {  // sky: one triangle covering the screen
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    v_screen = p;
    vec4 far_point = u_inverse_view_projection * vec4(p * 2.0 - 1.0, 1.0, 1.0);
    v_world = far_point.xyz / far_point.w;  // the sky's direction is v_world − eye
    v_normal = vec3(0.0, 0.0, 1.0);
    v_local = vec4(0.0);
    gl_Position = vec4(p * 2.0 - 1.0, 0.9999, 1.0);
    return;
  }
  vec4 world = u_pre * (u_model * vec4(a_position, 1.0));
  v_world = world.xyz;
  v_normal = mat3(u_normal) * a_normal;
  v_local = vec4(a_position, a_normal.z);  // w: 0 on a cylinder's side, ±1 on its caps
  v_screen = vec2(0.0);
  gl_Position = u_view_projection * world;
}
)";

constexpr const char* kFragmentShader = R"(
in vec3 v_world;
in vec3 v_normal;
in vec4 v_local;
in vec2 v_screen;
uniform vec4 u_colour;
uniform float u_stripe;
uniform vec3 u_light;
uniform vec3 u_eye;
uniform float u_ground;
uniform float u_fade;
out vec4 frag_colour;
const vec3 kSkyTop = vec3(0.60, 0.74, 0.90);
const vec3 kHorizon = vec3(0.90, 0.92, 0.94);
const vec3 kGround = vec3(0.80, 0.77, 0.70);
vec3 fog(vec3 colour) {
  float d = length(v_world - u_eye);
  return mix(colour, kHorizon, clamp((d - 35.0) / 110.0, 0.0, 1.0));
}
void main() {
  if (kMode == 3) {  // brighter towards the horizon, seamless with the fogged ground
    float elevation = normalize(v_world - u_eye).z;
    frag_colour = vec4(mix(kHorizon, kSkyTop, smoothstep(0.0, 0.45, elevation)), 1.0);
    return;
  }
  if (kMode == 1) {  // ground: a 2 m grid with a heavier line every 10 m
    vec2 g = v_world.xy / 2.0;
    vec2 w = max(fwidth(g), vec2(1e-4));
    vec2 f = abs(fract(g - 0.5) - 0.5) / w;
    float line = 1.0 - min(min(f.x, f.y), 1.0);
    vec2 g10 = v_world.xy / 10.0;
    vec2 f10 = abs(fract(g10 - 0.5) - 0.5) / max(fwidth(g10), vec2(1e-4));
    float major = 1.0 - min(min(f10.x, f10.y) / 1.5, 1.0);
    vec3 colour = mix(kGround, kGround * 0.78, max(line * 0.7, major));
    frag_colour = vec4(fog(colour), 1.0);
    return;
  }
  if (kMode == 2) {  // shadow projected on the ground
    frag_colour = vec4(fog(kGround * 0.62), 1.0);
    return;
  }
  vec3 n = normalize(v_normal);
  vec3 base = u_colour.rgb;
  float radial = length(v_local.xy);
  if (u_stripe < 1.5 && abs(v_local.w) < 0.5 && radial > 0.985 && -v_local.x / radial > u_stripe) {
    base = base * 0.35;  // the stripe along the back, opposite the legs
  }
  base = mix(base, vec3(1.0), u_fade * 0.65);
  vec3 l = normalize(u_light);
  vec3 v = normalize(u_eye - v_world);
  float diffuse = max(dot(n, l), 0.0);
  float fill = max(dot(n, normalize(vec3(-0.6, -0.4, 0.2))), 0.0) * 0.25;
  vec3 ambient = mix(kGround * 0.55, kSkyTop, n.z * 0.5 + 0.5) * 0.45;
  float specular = pow(max(dot(n, normalize(l + v)), 0.0), 48.0) * 0.35;
  vec3 colour = base * (ambient + 0.75 * diffuse + fill) + vec3(specular);
  frag_colour = vec4(fog(colour), 1.0);
}
)";

// The shading modes, each its own program: llvmpipe runs both sides of a branch on a uniform for
// every fragment, so one program with a mode uniform paid for the ground's grid and the lighting on
// every pixel of the sky.
constexpr int kObjectMode = 0, kGroundMode = 1, kShadowMode = 2, kSkyMode = 3;

std::string specialised(const char* body, int mode) {
  return "#version 330 core\nconst int kMode = " + std::to_string(mode) + ";\n" + body;
}

unsigned compile(const GlApi& gl, unsigned kind, const std::string& text) {
  const unsigned shader = gl.CreateShader(kind);
  const char* source = text.c_str();
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  int ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok == 0) {
    char log[2048] = {};
    gl.GetShaderInfoLog(shader, sizeof(log), nullptr, log);
    gl.DeleteShader(shader);
    throw std::runtime_error(std::string("3D view shader does not compile: ") + log);
  }
  return shader;
}

// [SECTION] Meshes
// Vertices are (position, normal) pairs of 3 floats each.

void push_vertex(std::vector<float>& out, const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  out.insert(out.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()});
}

// Radius 1 around z, from z = 0 to z = 1, with both end caps; closed, counter-clockwise seen from
// outside (the 3D view culls back faces).
void cylinder_mesh(int segments, std::vector<float>& v, std::vector<unsigned>& idx) {
  for (int ring = 0; ring < 2; ++ring) {
    for (int k = 0; k <= segments; ++k) {
      const float a =
          2.0f * static_cast<float>(kPi) * static_cast<float>(k) / static_cast<float>(segments);
      const Eigen::Vector3f n(std::cos(a), std::sin(a), 0.0f);
      push_vertex(v, Eigen::Vector3f(n.x(), n.y(), static_cast<float>(ring)), n);
    }
  }
  const unsigned row = static_cast<unsigned>(segments) + 1;
  for (unsigned k = 0; k < static_cast<unsigned>(segments); ++k) {
    idx.insert(idx.end(), {k, k + 1, row + k + 1, k, row + k + 1, row + k});
  }
  for (int cap = 0; cap < 2; ++cap) {
    const float z = static_cast<float>(cap);
    const Eigen::Vector3f n(0.0f, 0.0f, cap == 0 ? -1.0f : 1.0f);
    const unsigned centre = static_cast<unsigned>(v.size() / 6);
    push_vertex(v, Eigen::Vector3f(0.0f, 0.0f, z), n);
    for (int k = 0; k <= segments; ++k) {
      const float a =
          2.0f * static_cast<float>(kPi) * static_cast<float>(k) / static_cast<float>(segments);
      push_vertex(v, Eigen::Vector3f(std::cos(a), std::sin(a), z), n);
    }
    for (unsigned k = 0; k < static_cast<unsigned>(segments); ++k) {
      if (cap == 0) {  // facing −z
        idx.insert(idx.end(), {centre, centre + 2 + k, centre + 1 + k});
      } else {
        idx.insert(idx.end(), {centre, centre + 1 + k, centre + 2 + k});
      }
    }
  }
}

// Closed, counter-clockwise seen from outside.
void sphere_mesh(int slices, int stacks, std::vector<float>& v, std::vector<unsigned>& idx) {
  for (int i = 0; i <= stacks; ++i) {
    const float polar =
        static_cast<float>(kPi) * static_cast<float>(i) / static_cast<float>(stacks);
    for (int k = 0; k <= slices; ++k) {
      const float a =
          2.0f * static_cast<float>(kPi) * static_cast<float>(k) / static_cast<float>(slices);
      const Eigen::Vector3f n(std::sin(polar) * std::cos(a), std::sin(polar) * std::sin(a),
                              std::cos(polar));
      push_vertex(v, 0.97f * n, n);  // just inside radius 1, so no stripe is drawn on spheres
    }
  }
  const unsigned row = static_cast<unsigned>(slices) + 1;
  for (unsigned i = 0; i < static_cast<unsigned>(stacks); ++i) {
    for (unsigned k = 0; k < static_cast<unsigned>(slices); ++k) {
      const unsigned a = i * row + k;
      idx.insert(idx.end(), {a, a + row, a + 1, a + 1, a + row, a + row + 1});
    }
  }
}

// [SECTION] Camera and projection

Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                        const Eigen::Vector3f& up) {
  const Eigen::Vector3f f = (target - eye).normalized();
  Eigen::Vector3f s = f.cross(up);
  if (s.norm() < 1e-6f) s = f.cross(Eigen::Vector3f::UnitY());
  s.normalize();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4f perspective(float fovy, float aspect, float near, float far) {
  const float t = 1.0f / std::tan(fovy / 2.0f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2.0f * far * near / (near - far);
  m(3, 2) = -1.0f;
  return m;
}

Eigen::Vector3d eye_position(const Camera& camera) {
  return camera.target +
         camera.distance * Eigen::Vector3d(std::cos(camera.pitch) * std::cos(camera.yaw),
                                           std::cos(camera.pitch) * std::sin(camera.yaw),
                                           std::sin(camera.pitch));
}

// Rays from the light travel along −light; points are flattened onto z = ground along them.
// Whether the ground, and the robots' shadows on it, are drawn: it is on and the camera above it.
bool ground_shown(const SceneSpec& spec) {
  return spec.ground && eye_position(spec.camera).z() > spec.ground_height;
}

Eigen::Matrix4f shadow_matrix(const Eigen::Vector3f& light, float ground) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m(0, 2) = -light.x() / light.z();
  m(0, 3) = light.x() / light.z() * ground;
  m(1, 2) = -light.y() / light.z();
  m(1, 3) = light.y() / light.z() * ground;
  m(2, 2) = 0.0f;
  m(2, 3) = ground + 0.02f;
  return m;
}

const Eigen::Vector3f kLight = Eigen::Vector3f(0.35f, 0.25f, 1.0f).normalized();

Eigen::Matrix4f transform(const Eigen::Vector3f& translation, const Eigen::Matrix3f& rotation,
                          const Eigen::Vector3f& scale) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<3, 3>(0, 0) = rotation * scale.asDiagonal();
  m.block<3, 1>(0, 3) = translation;
  return m;
}

Eigen::Matrix3f rotation_y(float angle) {
  return Eigen::AngleAxisf(angle, Eigen::Vector3f::UnitY()).toRotationMatrix();
}

}  // namespace

const char* to_string(CameraPreset preset) {
  switch (preset) {
    case CameraPreset::kThreeQuarter:
      return "three-quarter";
    case CameraPreset::kSide:
      return "side";
    case CameraPreset::kFront:
      return "front";
    case CameraPreset::kTop:
      return "top";
    case CameraPreset::kStrip:
      return "strip";
  }
  return "three-quarter";
}

CameraPreset parse_camera_preset(const std::string& name) {
  for (CameraPreset p : {CameraPreset::kThreeQuarter, CameraPreset::kSide, CameraPreset::kFront,
                         CameraPreset::kTop, CameraPreset::kStrip}) {
    if (name == to_string(p)) return p;
  }
  throw std::invalid_argument("camera must be three-quarter, side, front, top or strip, got '" +
                              name + "'");
}

Camera camera_preset(CameraPreset preset) {
  Camera camera;
  switch (preset) {
    case CameraPreset::kThreeQuarter:
      break;
    case CameraPreset::kSide:  // looking at the bending plane (e2, e3) from +e1
      camera.yaw = 0.0;
      camera.pitch = 0.12;
      break;
    case CameraPreset::kFront:  // looking along the spine e2 from the head's side
      camera.yaw = kPi / 2;
      camera.pitch = 0.12;
      break;
    case CameraPreset::kStrip:  // mostly along the spine: the half turn is seen in the image plane
      camera.yaw = 1.2;
      camera.pitch = 0.2;
      break;
    case CameraPreset::kTop:
      camera.yaw = 0.0;
      camera.pitch = 1.45;
      camera.target = Eigen::Vector3d(0.0, 0.0, 0.0);
      break;
  }
  return camera;
}

std::optional<Eigen::Vector2f> project(const SceneView& view, const Eigen::Vector3d& world) {
  const Eigen::Vector4f clip =
      view.view_projection * Eigen::Vector4f(static_cast<float>(world.x()),
                                             static_cast<float>(world.y()),
                                             static_cast<float>(world.z()), 1.0f);
  if (clip.w() <= 1e-6f) return std::nullopt;
  const float x = clip.x() / clip.w();
  const float y = clip.y() / clip.w();
  return Eigen::Vector2f((x * 0.5f + 0.5f) * static_cast<float>(view.width),
                         (0.5f - y * 0.5f) * static_cast<float>(view.height));
}

bool same_scene(const SceneSpec& a, const SceneSpec& b) {
  if (a.poses.size() != b.poses.size()) return false;
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    const ScenePose& p = a.poses[i];
    const ScenePose& q = b.poses[i];
    if (p.state != q.state || p.offset != q.offset || p.fade != q.fade) return false;
  }
  return a.half_length == b.half_length && a.radius == b.radius &&
         a.ground_height == b.ground_height && a.camera == b.camera && a.ground == b.ground &&
         a.axes == b.axes && a.shadows == b.shadows && a.coarse == b.coarse &&
         a.axes_position == b.axes_position;
}

Eigen::Vector3d axes_origin(const SceneSpec& spec) {
  return Eigen::Vector3d(spec.axes_position.x(), spec.axes_position.y(), spec.ground_height + 0.05);
}

Camera frame_poses(const Camera& base, const std::vector<ScenePose>& poses, double aspect) {
  if (poses.empty()) return base;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const ScenePose& p : poses) centre += p.offset;
  centre /= static_cast<double>(poses.size());
  double spread = 0.0;
  for (const ScenePose& p : poses) spread = std::max(spread, (p.offset - centre).norm());
  Camera camera = base;
  camera.target = base.target + centre;
  // Far enough that the strip fits across and one robot (about ±6.5 m with legs) fits up and down.
  const double tan_v = std::tan(base.field_of_view / 2);
  const double tan_h = tan_v * std::max(aspect, 0.1);
  // The strip runs along x; seen at yaw, its near end is spread·|cos yaw| closer than the centre.
  const double across = spread * std::abs(std::sin(base.yaw)) + 5.0;
  const double nearer = spread * std::abs(std::cos(base.yaw)) * std::cos(base.pitch);
  camera.distance = std::max(across / tan_h + nearer, 6.5 / tan_v + nearer);
  return camera;
}

// [SECTION] Robot parts

namespace {

struct RobotPart {
  enum Shape { kCylinder, kSphere } shape;
  Eigen::Matrix4f local;  // in the body's frame: x = legs, y = axis × legs, z = axis, origin O
  float shade;            // multiplies the body colour
  float stripe;           // > 1.5: none
  bool small = false;     // drawn with the coarse meshes (legs, tail, eyes, ears)
  bool casts_shadow = true;
};

}  // namespace

// [SECTION] SceneRenderer

SceneRenderer::Program SceneRenderer::build_program(int mode) {
  const unsigned vs = compile(gl_, GL_VERTEX_SHADER, specialised(kVertexShader, mode));
  const unsigned fs = compile(gl_, GL_FRAGMENT_SHADER, specialised(kFragmentShader, mode));
  Program program;
  program.id = gl_.CreateProgram();
  gl_.AttachShader(program.id, vs);
  gl_.AttachShader(program.id, fs);
  gl_.LinkProgram(program.id);
  gl_.DeleteShader(vs);
  gl_.DeleteShader(fs);
  int ok = 0;
  gl_.GetProgramiv(program.id, GL_LINK_STATUS, &ok);
  if (ok == 0) {
    char log[2048] = {};
    gl_.GetProgramInfoLog(program.id, sizeof(log), nullptr, log);
    gl_.DeleteProgram(program.id);
    throw std::runtime_error(std::string("3D view shaders do not link: ") + log);
  }
  const auto location = [&](const char* name) { return gl_.GetUniformLocation(program.id, name); };
  Uniforms& u = program.uniforms;
  u.model = location("u_model");
  u.normal = location("u_normal");
  u.pre = location("u_pre");
  u.view_projection = location("u_view_projection");
  u.inverse_view_projection = location("u_inverse_view_projection");
  u.colour = location("u_colour");
  u.stripe = location("u_stripe");
  u.light = location("u_light");
  u.eye = location("u_eye");
  u.ground = location("u_ground");
  u.fade = location("u_fade");
  return program;
}

SceneRenderer::SceneRenderer(const GlApi& gl, int samples) : gl_(gl) {
  for (int mode = 0; mode < kModes; ++mode) {
    try {
      programs_[static_cast<std::size_t>(mode)] = build_program(mode);
    } catch (...) {
      for (const Program& p : programs_) gl_.DeleteProgram(p.id);
      throw;
    }
  }
  std::vector<float> v;
  std::vector<unsigned> idx;
  cylinder_mesh(48, v, idx);
  cylinder_ = upload(v, idx);
  v.clear();
  idx.clear();
  sphere_mesh(24, 14, v, idx);
  sphere_ = upload(v, idx);
  v.clear();
  idx.clear();
  cylinder_mesh(16, v, idx);
  cylinder_coarse_ = upload(v, idx);
  v.clear();
  idx.clear();
  sphere_mesh(12, 8, v, idx);
  sphere_coarse_ = upload(v, idx);
  v.clear();
  idx.clear();
  const Eigen::Vector3f up(0.0f, 0.0f, 1.0f);
  push_vertex(v, Eigen::Vector3f(-400.0f, -400.0f, 0.0f), up);
  push_vertex(v, Eigen::Vector3f(400.0f, -400.0f, 0.0f), up);
  push_vertex(v, Eigen::Vector3f(400.0f, 400.0f, 0.0f), up);
  push_vertex(v, Eigen::Vector3f(-400.0f, 400.0f, 0.0f), up);
  idx = {0, 1, 2, 0, 2, 3};
  quad_ = upload(v, idx);
  gl_.GenVertexArrays(1, &empty_vao_);
  gl_.BindVertexArray(0);

  int max_samples = 0;
  gl_.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = std::clamp(samples, 0, max_samples);
}

SceneRenderer::~SceneRenderer() {
  for (auto& [slot, t] : targets_) release(t);
  for (Mesh* m : {&cylinder_, &sphere_, &cylinder_coarse_, &sphere_coarse_, &quad_}) {
    gl_.DeleteVertexArrays(1, &m->vao);
    gl_.DeleteBuffers(1, &m->vbo);
    gl_.DeleteBuffers(1, &m->ebo);
  }
  gl_.DeleteVertexArrays(1, &empty_vao_);
  for (const Program& p : programs_) gl_.DeleteProgram(p.id);
}

SceneRenderer::Mesh SceneRenderer::upload(const std::vector<float>& vertices,
                                          const std::vector<unsigned>& indices) {
  Mesh mesh;
  mesh.count = static_cast<int>(indices.size());
  gl_.GenVertexArrays(1, &mesh.vao);
  gl_.BindVertexArray(mesh.vao);
  gl_.GenBuffers(1, &mesh.vbo);
  gl_.BindBuffer(GL_ARRAY_BUFFER, mesh.vbo);
  gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                 vertices.data(), GL_STATIC_DRAW);
  gl_.GenBuffers(1, &mesh.ebo);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh.ebo);
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(indices.size() * sizeof(unsigned)), indices.data(),
                 GL_STATIC_DRAW);
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  gl_.EnableVertexAttribArray(1);
  gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                          reinterpret_cast<const void*>(3 * sizeof(float)));
  gl_.BindVertexArray(0);
  return mesh;
}

SceneRenderer::Buffers SceneRenderer::create_buffers(int width, int height) {
  Buffers b;
  gl_.GenRenderbuffers(1, &b.color_rb);
  gl_.BindRenderbuffer(GL_RENDERBUFFER, b.color_rb);
  gl_.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, width, height);
  gl_.GenRenderbuffers(1, &b.depth_rb);
  gl_.BindRenderbuffer(GL_RENDERBUFFER, b.depth_rb);
  gl_.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, width,
                                     height);
  gl_.GenFramebuffers(1, &b.fbo);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, b.fbo);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, b.color_rb);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, b.depth_rb);
  const bool complete = gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  if (!complete) {
    release(b);
    throw std::runtime_error("the 3D view's multisampled framebuffer is incomplete");
  }
  return b;
}

void SceneRenderer::release(Buffers& b) {
  gl_.DeleteFramebuffers(1, &b.fbo);
  gl_.DeleteRenderbuffers(1, &b.color_rb);
  gl_.DeleteRenderbuffers(1, &b.depth_rb);
  b = Buffers{};
}

void SceneRenderer::release(Target& t) {
  release(t.msaa);
  release(t.background);
  gl_.DeleteFramebuffers(1, &t.resolve_fbo);
  gl_.DeleteTextures(1, &t.texture);
  t = Target{};
}

SceneRenderer::Target& SceneRenderer::target(int slot, int width, int height) {
  Target& t = targets_[slot];
  if (t.width == width && t.height == height && t.msaa.fbo != 0) return t;
  if (t.msaa.fbo != 0) release(t);
  t.msaa = create_buffers(width, height);
  const TextureTarget resolved =
      create_texture_target(gl_, width, height, GL_LINEAR, "the 3D view's texture framebuffer");
  t.texture = resolved.texture;
  t.resolve_fbo = resolved.fbo;
  t.width = width;
  t.height = height;
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  return t;
}

bool SceneRenderer::keeps_background(int slot) const {
  const auto it = targets_.find(slot);
  return it != targets_.end() && it->second.kept.has_value();
}

void SceneRenderer::use(int mode) {
  const Program& program = programs_[static_cast<std::size_t>(mode)];
  if (current_ == &program) return;
  gl_.UseProgram(program.id);
  current_ = &program;
}

void SceneRenderer::draw_mesh(const Mesh& mesh, const Eigen::Matrix4f& model,
                              const Eigen::Vector4f& colour, float stripe) {
  Eigen::Matrix4f normal = Eigen::Matrix4f::Identity();
  normal.block<3, 3>(0, 0) = model.block<3, 3>(0, 0).inverse().transpose();
  const Uniforms& u = current_->uniforms;
  gl_.UniformMatrix4fv(u.model, 1, GL_FALSE, model.data());
  gl_.UniformMatrix4fv(u.normal, 1, GL_FALSE, normal.data());
  gl_.Uniform4fv(u.colour, 1, colour.data());
  gl_.Uniform1f(u.stripe, stripe);
  gl_.BindVertexArray(mesh.vao);
  gl_.DrawElements(GL_TRIANGLES, mesh.count, GL_UNSIGNED_INT, nullptr);
}

namespace {

// Front body (B1) orange, rear body (B2) blue: the same colours as θ1 and θ2 in the plots.
const Eigen::Vector3f kBodyColour[2] = {Eigen::Vector3f(0.93f, 0.55f, 0.20f),
                                        Eigen::Vector3f(0.26f, 0.52f, 0.82f)};

std::vector<RobotPart> body_parts(int body, double half_length, double radius) {
  using Part = RobotPart;
  const float l2 = static_cast<float>(2.0 * half_length);  // body length
  const float r = static_cast<float>(radius);
  std::vector<Part> parts;
  parts.push_back(
      {Part::kCylinder,
       transform(Eigen::Vector3f::Zero(), Eigen::Matrix3f::Identity(), Eigen::Vector3f(r, r, l2)),
       1.0f, 0.93f});
  // Two legs near the far end, pointing along the legs direction (local x).
  const Eigen::Matrix3f along_x = rotation_y(static_cast<float>(kPi) / 2.0f);
  for (float side : {-1.0f, 1.0f}) {
    parts.push_back({Part::kCylinder,
                     transform(Eigen::Vector3f(0.55f * r, side * 0.5f * r, 0.8f * l2), along_x,
                               Eigen::Vector3f(0.22f * r, 0.22f * r, 1.35f * r)),
                     0.7f, 2.0f, true});
  }
  if (body == 0) {  // head with eyes looking forward, along the front body's axis
    const Eigen::Vector3f head(-0.15f * r, 0.0f, l2 + 0.45f * r);
    parts.push_back(
        {Part::kSphere,
         transform(head, Eigen::Matrix3f::Identity(), Eigen::Vector3f::Constant(0.85f * r)), 1.0f,
         2.0f});
    for (float side : {-1.0f, 1.0f}) {
      const Eigen::Vector3f eye =
          head + 0.8f * r * Eigen::Vector3f(-0.35f, side * 0.4f, 0.85f).normalized();
      parts.push_back(
          {Part::kSphere,
           transform(eye, Eigen::Matrix3f::Identity(), Eigen::Vector3f::Constant(0.17f * r)), 0.12f,
           2.0f, true, false});
      const Eigen::Vector3f ear =
          head + 0.75f * r * Eigen::Vector3f(-0.8f, side * 0.45f, 0.2f).normalized();
      parts.push_back(
          {Part::kSphere,
           transform(ear, Eigen::Matrix3f::Identity(), Eigen::Vector3f(0.38f, 0.22f, 0.22f) * r),
           0.8f, 2.0f, true});
    }
  } else {  // tail, raised away from the legs
    parts.push_back({Part::kCylinder,
                     transform(Eigen::Vector3f(-0.55f * r, 0.0f, l2 - 0.3f * r), rotation_y(-0.55f),
                               Eigen::Vector3f(0.14f * r, 0.14f * r, 2.6f * r)),
                     0.75f, 2.0f, true});
  }
  return parts;
}

// One part of a posed robot: the joint's sphere (body −1) or a part of body 0 or 1, in the world.
struct PlacedPart {
  RobotPart part;
  int body;
  Eigen::Matrix4f world;
};

std::vector<PlacedPart> placed_parts(const ScenePose& pose, const SceneSpec& spec) {
  const RobotPose robot = robot_pose(pose.state, spec.half_length);
  const Eigen::Vector3f joint = robot.joint.cast<float>() + pose.offset.cast<float>();
  const float r = static_cast<float>(spec.radius);
  std::vector<PlacedPart> placed;
  const RobotPart joint_part{
      RobotPart::kSphere,
      transform(joint, Eigen::Matrix3f::Identity(), Eigen::Vector3f::Constant(0.97f * r)), 1.0f,
      2.0f};
  placed.push_back({joint_part, -1, joint_part.local});
  for (int i = 0; i < 2; ++i) {
    const BodyPose& body = robot.bodies[static_cast<std::size_t>(i)];
    Eigen::Matrix4f frame = Eigen::Matrix4f::Identity();
    frame.block<3, 3>(0, 0) = body.rotation.cast<float>();
    frame.block<3, 1>(0, 3) = joint;
    for (const RobotPart& part : body_parts(i, spec.half_length, spec.radius)) {
      placed.push_back({part, i, frame * part.local});
    }
  }
  return placed;
}

}  // namespace

void SceneRenderer::draw_robot(const ScenePose& pose, const SceneSpec& spec,
                               const Eigen::Matrix4f& pre, int mode) {
  use(mode);
  gl_.UniformMatrix4fv(current_->uniforms.pre, 1, GL_FALSE, pre.data());
  gl_.Uniform1f(current_->uniforms.fade, pose.fade);
  // Shadows and the small poses of a strip use the coarse meshes: they are flat or tiny.
  const bool coarse = mode == kShadowMode || spec.coarse;
  for (const PlacedPart& placed : placed_parts(pose, spec)) {
    const RobotPart& part = placed.part;
    if (mode == kShadowMode && !part.casts_shadow) continue;
    const Eigen::Vector3f c = placed.body < 0
                                  ? Eigen::Vector3f(0.55f, 0.55f, 0.58f)
                                  : Eigen::Vector3f(kBodyColour[placed.body] * part.shade);
    const bool low = coarse || part.small;
    const Mesh& mesh = part.shape == RobotPart::kCylinder ? (low ? cylinder_coarse_ : cylinder_)
                                                          : (low ? sphere_coarse_ : sphere_);
    draw_mesh(mesh, placed.world, Eigen::Vector4f(c.x(), c.y(), c.z(), 1.0f), part.stripe);
  }
}

SceneRenderer::PixelRect SceneRenderer::robots_footprint(const SceneSpec& spec,
                                                         const Eigen::Matrix4f& view_projection,
                                                         int width, int height) const {
  const Eigen::Matrix4f flatten = shadow_matrix(kLight, static_cast<float>(spec.ground_height));
  const bool shadows = spec.shadows && ground_shown(spec);
  float x0 = static_cast<float>(width), y0 = static_cast<float>(height), x1 = 0.0f, y1 = 0.0f;
  for (const ScenePose& pose : spec.poses) {
    for (const PlacedPart& placed : placed_parts(pose, spec)) {
      // The part lies in the image of its mesh's box (cylinder z 0…1, sphere −1…1), and its
      // shadow in the flattened image: the projected corners bound both.
      const float z0 = placed.part.shape == RobotPart::kCylinder ? 0.0f : -1.0f;
      const int corners = shadows && placed.part.casts_shadow ? 16 : 8;
      for (int corner = 0; corner < corners; ++corner) {
        Eigen::Vector4f p =
            placed.world * Eigen::Vector4f((corner & 1) ? 1.0f : -1.0f, (corner & 2) ? 1.0f : -1.0f,
                                           (corner & 4) ? 1.0f : z0, 1.0f);
        if (corner >= 8) p = flatten * p;
        const Eigen::Vector4f clip = view_projection * p;
        if (clip.w() < 0.5f) return PixelRect{0, 0, width, height};  // near or behind the camera
        const float x = (clip.x() / clip.w() * 0.5f + 0.5f) * static_cast<float>(width);
        const float y = (clip.y() / clip.w() * 0.5f + 0.5f) * static_cast<float>(height);
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
    }
  }
  // Two pixels more for the rasteriser's rounding and the multisample footprint.
  PixelRect r;
  r.x0 = std::clamp(static_cast<int>(std::floor(x0)) - 2, 0, width);
  r.y0 = std::clamp(static_cast<int>(std::floor(y0)) - 2, 0, height);
  r.x1 = std::clamp(static_cast<int>(std::ceil(x1)) + 2, r.x0, width);
  r.y1 = std::clamp(static_cast<int>(std::ceil(y1)) + 2, r.y0, height);
  return r;
}

void SceneRenderer::set_frame_uniforms(const Eigen::Matrix4f& view_projection,
                                       const Eigen::Vector3f& eye, float ground) {
  const Eigen::Matrix4f inverse = view_projection.inverse();
  const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
  for (const Program& p : programs_) {  // the same in every mode
    const Uniforms& u = p.uniforms;
    gl_.UseProgram(p.id);
    gl_.UniformMatrix4fv(u.view_projection, 1, GL_FALSE, view_projection.data());
    gl_.UniformMatrix4fv(u.inverse_view_projection, 1, GL_FALSE, inverse.data());
    gl_.Uniform3fv(u.light, 1, kLight.data());
    gl_.Uniform3fv(u.eye, 1, eye.data());
    gl_.Uniform1f(u.ground, ground);
    gl_.UniformMatrix4fv(u.pre, 1, GL_FALSE, identity.data());
    gl_.Uniform1f(u.fade, 0.0f);
  }
  current_ = nullptr;
}

// World axes standing on the ground: x red, y green, z (up) blue, 4 m long.
void SceneRenderer::draw_axes(const SceneSpec& spec) {
  if (!spec.axes) return;
  use(kObjectMode);
  const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
  gl_.UniformMatrix4fv(current_->uniforms.pre, 1, GL_FALSE, identity.data());
  gl_.Uniform1f(current_->uniforms.fade, 0.0f);
  const Eigen::Vector3f origin = axes_origin(spec).cast<float>();
  const Eigen::Matrix3f to_axis[3] = {
      rotation_y(static_cast<float>(kPi) / 2.0f),
      Eigen::AngleAxisf(-static_cast<float>(kPi) / 2.0f, Eigen::Vector3f::UnitX())
          .toRotationMatrix(),
      Eigen::Matrix3f::Identity()};
  const Eigen::Vector4f axis_colour[3] = {Eigen::Vector4f(0.85f, 0.2f, 0.2f, 1.0f),
                                          Eigen::Vector4f(0.2f, 0.65f, 0.25f, 1.0f),
                                          Eigen::Vector4f(0.2f, 0.3f, 0.9f, 1.0f)};
  const float length = static_cast<float>(kAxesLength);
  for (int a = 0; a < 3; ++a) {
    draw_mesh(cylinder_coarse_,
              transform(origin, to_axis[a], Eigen::Vector3f(0.12f, 0.12f, length)), axis_colour[a],
              2.0f);
    draw_mesh(sphere_coarse_,
              transform(origin + length * to_axis[a].col(2), Eigen::Matrix3f::Identity(),
                        Eigen::Vector3f::Constant(0.3f)),
              axis_colour[a], 2.0f);
  }
}

// After everything in front of them, so that the depth test rejects their hidden fragments
// before they are shaded (llvmpipe shades fragment by fragment).
void SceneRenderer::draw_ground_and_sky(const SceneSpec& spec) {
  const float ground = static_cast<float>(spec.ground_height);
  if (ground_shown(spec)) {
    use(kGroundMode);
    draw_mesh(quad_,
              transform(Eigen::Vector3f(0.0f, 0.0f, ground), Eigen::Matrix3f::Identity(),
                        Eigen::Vector3f::Ones()),
              Eigen::Vector4f::Ones(), 2.0f);
  }
  use(kSkyMode);
  gl_.BindVertexArray(empty_vao_);
  gl_.DrawArrays(GL_TRIANGLES, 0, 3);
}

// Just above the ground (shadow_matrix), so they pass the depth test over it in either order.
void SceneRenderer::draw_shadows(const SceneSpec& spec) {
  const float ground = static_cast<float>(spec.ground_height);
  if (!spec.shadows || !ground_shown(spec)) return;
  const Eigen::Matrix4f flatten = shadow_matrix(kLight, ground);
  for (const ScenePose& pose : spec.poses) draw_robot(pose, spec, flatten, kShadowMode);
}

SceneView SceneRenderer::render(int slot, const SceneSpec& spec, int width, int height) {
  if (width < 1 || height < 1) {
    throw std::invalid_argument("3D view size must be positive, got " + std::to_string(width) +
                                "x" + std::to_string(height));
  }
  Target& t = target(slot, width, height);
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const Eigen::Vector3f eye = eye_position(spec.camera).cast<float>();
  SceneView view;
  view.texture = t.texture;
  view.width = width;
  view.height = height;
  view.view_projection =
      perspective(static_cast<float>(spec.camera.field_of_view), aspect, 0.5f, 600.0f) *
      look_at(eye, spec.camera.target.cast<float>(), Eigen::Vector3f::UnitZ());
  if (t.drawn && same_scene(*t.drawn, spec)) return view;

  // The background alone: the scene without its poses.
  SceneSpec background = spec;
  background.poses.clear();
  bool keep = t.kept && same_scene(*t.kept, background);
  if (!keep) t.kept.reset();
  bool seen_before = false;  // the last scene drawn had this background
  if (t.drawn) {
    SceneSpec last_background = *t.drawn;
    last_background.poses.clear();
    seen_before = same_scene(last_background, background);
  }
  t.drawn = spec;

  gl_.Viewport(0, 0, width, height);
  gl_.Disable(GL_SCISSOR_TEST);
  gl_.Disable(GL_BLEND);
  // Every mesh is closed and the camera is never under the ground it draws: back faces are hidden
  // and culled (they were half of llvmpipe's triangles).
  gl_.Enable(GL_CULL_FACE);
  gl_.CullFace(GL_BACK);
  gl_.DepthMask(GL_TRUE);
  gl_.Enable(GL_DEPTH_TEST);
  gl_.DepthFunc(GL_LEQUAL);
  gl_.ClearColor(0.9f, 0.92f, 0.94f, 1.0f);
  set_frame_uniforms(view.view_projection, eye, static_cast<float>(spec.ground_height));

  // The second time in a row that the poses move in front of one background, it is kept.
  if (!keep && seen_before && !spec.poses.empty()) {
    if (t.background.fbo == 0) t.background = create_buffers(width, height);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, t.background.fbo);
    gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    draw_axes(background);
    draw_ground_and_sky(background);
    t.kept = background;
    keep = true;
  }

  const auto draw_robots = [&] {
    for (const ScenePose& pose : spec.poses) {
      draw_robot(pose, spec, Eigen::Matrix4f::Identity(), kObjectMode);
    }
  };
  const PixelRect robots = robots_footprint(spec, view.view_projection, width, height);
  PixelRect changed{0, 0, width, height};  // what this render changes in the target
  if (keep) {
    // The last frame differs from the background only where its robots were: restore that and
    // draw the new robots; both rectangles together are what changes.
    if (t.robots) {
      changed = PixelRect{std::min(robots.x0, t.robots->x0), std::min(robots.y0, t.robots->y0),
                          std::max(robots.x1, t.robots->x1), std::max(robots.y1, t.robots->y1)};
    }
    gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, t.background.fbo);
    gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, t.msaa.fbo);
    gl_.BlitFramebuffer(changed.x0, changed.y0, changed.x1, changed.y1, changed.x0, changed.y0,
                        changed.x1, changed.y1, GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT,
                        GL_NEAREST);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, t.msaa.fbo);
    draw_shadows(spec);
    draw_robots();
  } else {
    // Near to far: robots and axes, shadows, then the ground and sky behind them.
    gl_.BindFramebuffer(GL_FRAMEBUFFER, t.msaa.fbo);
    gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    draw_robots();
    draw_axes(spec);
    draw_shadows(spec);
    draw_ground_and_sky(spec);
  }

  t.robots = robots;
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, t.msaa.fbo);
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, t.resolve_fbo);
  gl_.BlitFramebuffer(changed.x0, changed.y0, changed.x1, changed.y1, changed.x0, changed.y0,
                      changed.x1, changed.y1, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl_.BindVertexArray(0);
  gl_.UseProgram(0);
  gl_.Disable(GL_DEPTH_TEST);
  gl_.Disable(GL_CULL_FACE);
  return view;
}

}  // namespace felis::ui
