// Draws a SceneFrame (render/skeleton_scene.h) with OpenGL 3.3 core into the bound framebuffer:
// the floor (grid, contact shadows, fade), the trail and contact discs on it, the figure's
// bones and joints (instanced cylinders and spheres), then its ghosts blended over.
#pragma once

#include <memory>

#include "render/gl_api.h"
#include "render/orbit_camera.h"
#include "render/shader_program.h"
#include "render/skeleton_scene.h"

namespace xmogen::render {

// A rectangle of pixels, GL's bottom-left origin.
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

struct ViewColours {
  glm::vec3 background{0.965f, 0.957f, 0.937f};
  glm::vec3 floor{0.925f, 0.918f, 0.898f};
  glm::vec3 grid_line{0.70f, 0.71f, 0.73f};
  glm::vec4 trail{0.50f, 0.53f, 0.59f, 0.9f};
};

class SkeletonRenderer {
 public:
  // Compiles the shaders and builds the meshes in the current context. Throws
  // std::runtime_error naming the shader when one does not compile.
  explicit SkeletonRenderer(const GlApi& gl);
  ~SkeletonRenderer();
  SkeletonRenderer(const SkeletonRenderer&) = delete;
  SkeletonRenderer& operator=(const SkeletonRenderer&) = delete;

  // Clears and draws into the bound framebuffer's (x, y, width, height) viewport (GL's
  // bottom-left origin). The floor is a disc of floor_radius around floor_centre (x, z) fading
  // into the background at its edge. When check_errors is set (tests do), any GL error raised
  // while drawing throws std::runtime_error naming it.
  void draw(const SceneFrame& scene, const OrbitCamera& camera, int x, int y, int width, int height,
            glm::vec2 floor_centre, float floor_radius);
  // The same picture, but only the pixels inside `clip` are cleared and drawn (the rest of the
  // framebuffer is left as it is): a view drawn a band at a time over several frames.
  void draw(const SceneFrame& scene, const OrbitCamera& camera, int x, int y, int width, int height,
            glm::vec2 floor_centre, float floor_radius, const PixelRect& clip);

  const GlApi& gl() const { return gl_; }
  // Bone, joint and contact-disc instances the last draw sent to GL (a band leaves out those
  // that cannot touch it).
  int instancesDrawn() const { return instances_drawn_; }

  ViewColours colours;
  bool check_errors = false;
  // A clipped draw leaves out the bones and joints that cannot touch the clip rectangle. Off,
  // every instance goes through every band (the tests compare the two).
  bool cull_to_clip = true;

 private:
  struct Mesh {
    GLuint vao = 0, vertices = 0, indices = 0;
    GLsizei index_count = 0;
  };
  Mesh makeMesh(const std::vector<float>& vertices, const std::vector<unsigned>& indices);
  void drawInstances(const Mesh& mesh, const std::vector<glm::mat4>& models,
                     const std::vector<glm::vec4>& colours);
  struct ClipTest;  // skeleton_renderer.cpp: which instances can touch the clip rectangle
  void drawFigure(const std::vector<Capsule>& bones, const std::vector<Sphere>& joints, bool ghost,
                  const ClipTest& visible);

  const GlApi& gl_;
  std::unique_ptr<ShaderProgram> mesh_program_, ground_program_, flat_program_;
  Mesh cylinder_, sphere_, disc_, ghost_cylinder_, ghost_sphere_;
  GLuint instance_buffer_ = 0;
  GLuint ground_vao_ = 0, ground_buffer_ = 0, trail_vao_ = 0, trail_buffer_ = 0;
  int instances_drawn_ = 0;
};

}  // namespace xmogen::render
