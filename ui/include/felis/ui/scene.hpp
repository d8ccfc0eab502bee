// The 3D view (MODEL.md "Geometry"): the two cylinders posed by felis::robot_pose, with legs, a
// stripe on the legs' side, a head and a tail so that twist and orientation are visible; a ground
// plane with the robot's shadow, a horizon and world axes, so "upside down" and "landed" are
// obvious. Drawn with its own small OpenGL 3.3 renderer into an off-screen texture.
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "felis/model.hpp"

namespace felis::ui {

struct GlApi;

// An orbit camera around a target point, world z up (z = e3 of the body frame at χ = 0).
struct Camera {
  double yaw = 0.6;        // [rad] about world z, 0 looks from +x (the side of the bending plane)
  double pitch = 0.32;     // [rad] elevation above the horizon
  double distance = 22.0;  // [m] from the target
  Eigen::Vector3d target = Eigen::Vector3d(0.0, 0.0, -1.2);
  double field_of_view = 0.61;  // vertical [rad]
  bool operator==(const Camera&) const = default;
};

// kStrip looks along the spine, for a row of ghost poses.
enum class CameraPreset { kThreeQuarter, kSide, kFront, kTop, kStrip };

// "three-quarter" / "side" / "front" / "top" / "strip"; parse throws std::invalid_argument.
const char* to_string(CameraPreset preset);
CameraPreset parse_camera_preset(const std::string& name);
Camera camera_preset(CameraPreset preset);

// One robot to draw: a state, shifted by offset in the world (ghost poses side by side).
struct ScenePose {
  State state = State::Zero();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  float fade = 0.0f;  // 0: full colour; towards 1: washed out (earlier instants of a ghost strip)
};

struct SceneSpec {
  std::vector<ScenePose> poses;
  double half_length = 2.0;     // l [m]: joint to body centre, bodies are 2l long
  double radius = 1.0;          // [m]
  double ground_height = -8.0;  // [m] world z of the ground plane, below the robot's reach
  Camera camera;
  bool ground = true;
  bool axes = true;
  bool shadows = true;
  bool coarse = false;  // coarse meshes for every part (small poses, e.g. the dashboard's strip)
  Eigen::Vector2d axes_position = Eigen::Vector2d(-8.0, 4.0);  // world (x, y) of the axes' origin
};

// What a render produced: the texture to show and the matrix to place labels.
struct SceneView {
  unsigned texture = 0;  // GL texture name, RGBA, rows bottom-up (show with uv (0,1)–(1,0))
  int width = 0;
  int height = 0;
  Eigen::Matrix4f view_projection = Eigen::Matrix4f::Identity();
};

// World axes standing on the ground beside the robot: where they start and how long they are.
inline constexpr double kAxesLength = 4.0;  // [m]
Eigen::Vector3d axes_origin(const SceneSpec& spec);

// Exact equality of two scenes (same poses, camera and options): the picture would be the same.
bool same_scene(const SceneSpec& a, const SceneSpec& b);

// Pixel position (top-left origin) of a world point in a view, or nullopt behind the camera.
std::optional<Eigen::Vector2f> project(const SceneView& view, const Eigen::Vector3d& world);

// The camera that frames a strip of poses: the centre of their offsets, distance by their spread.
Camera frame_poses(const Camera& base, const std::vector<ScenePose>& poses, double aspect);

class SceneRenderer {
 public:
  // Compiles shaders and builds meshes; throws on GL errors. samples: multisampling of the 3D view
  // (0 off; clamped to what the context supports).
  SceneRenderer(const GlApi& gl, int samples);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Draws the scene into the render target of `slot` (one per on-screen view, resized as needed)
  // and restores the default framebuffer. The texture stays valid until the next render of slot.
  // A scene equal to the one the slot already holds is not drawn again. When a slot draws new
  // poses in front of the background (sky, ground, axes) it drew last time, the background is
  // kept from then on and copied instead of drawn, and only around the robots (where they were
  // and where they are now) is it copied and resolved: playback with a still camera shades, copies
  // and resolves only the robots and their shadows. Same pixels either way.
  SceneView render(int slot, const SceneSpec& spec, int width, int height);

  [[nodiscard]] int samples() const { return samples_; }
  // Whether slot keeps its background (for tests and benchmarks).
  [[nodiscard]] bool keeps_background(int slot) const;

 private:
  struct Mesh {
    unsigned vao = 0, vbo = 0, ebo = 0;
    int count = 0;
  };
  // Pixels [x0, x1) × [y0, y1) of a target, rows bottom-up as in OpenGL.
  struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  // A multisampled colour + depth framebuffer.
  struct Buffers {
    unsigned fbo = 0, color_rb = 0, depth_rb = 0;
  };
  struct Target {
    Buffers msaa;
    unsigned resolve_fbo = 0, texture = 0;
    int width = 0, height = 0;
    std::optional<SceneSpec> drawn;  // what the texture holds, to skip redrawing an unchanged scene
    Buffers background;              // sky, ground and axes alone, once kept
    std::optional<SceneSpec> kept;   // the scene (without poses) whose background is kept
    std::optional<PixelRect> robots;  // what the robots and shadows drawn last may cover
  };
  // A rectangle that holds every pixel the poses and their shadows can cover (the whole target when
  // a pose comes near the camera).
  PixelRect robots_footprint(const SceneSpec& spec, const Eigen::Matrix4f& view_projection,
                             int width, int height) const;
  Mesh upload(const std::vector<float>& vertices, const std::vector<unsigned>& indices);
  Target& target(int slot, int width, int height);
  Buffers create_buffers(int width, int height);
  void release(Buffers& buffers);
  void release(Target& target);
  void set_frame_uniforms(const Eigen::Matrix4f& view_projection, const Eigen::Vector3f& eye,
                          float ground);
  void draw_axes(const SceneSpec& spec);
  void draw_ground_and_sky(const SceneSpec& spec);
  void draw_shadows(const SceneSpec& spec);
  void draw_robot(const ScenePose& pose, const SceneSpec& spec, const Eigen::Matrix4f& pre,
                  int mode);
  void draw_mesh(const Mesh& mesh, const Eigen::Matrix4f& model, const Eigen::Vector4f& colour,
                 float stripe);

  struct Uniforms {
    int model = -1, normal = -1, pre = -1, view_projection = -1, inverse_view_projection = -1,
        colour = -1, stripe = -1, light = -1, eye = -1, ground = -1, fade = -1;
  };
  struct Program {
    unsigned id = 0;
    Uniforms uniforms;
  };
  // One program per shading mode (lit object, ground, shadow, sky), the mode a constant in each.
  static constexpr int kModes = 4;
  Program build_program(int mode);
  void use(int mode);

  const GlApi& gl_;
  std::array<Program, kModes> programs_{};
  const Program* current_ = nullptr;
  Mesh cylinder_, sphere_, cylinder_coarse_, sphere_coarse_, quad_;
  unsigned empty_vao_ = 0;
  int samples_ = 0;
  std::map<int, Target> targets_;
};

}  // namespace felis::ui
