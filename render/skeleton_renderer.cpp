#include "render/skeleton_renderer.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace xmogen::render {

namespace {

constexpr int kInstanceFloats = 20;  // model matrix (16) + colour (4)
constexpr int kMaxShadows = 32;      // ground.frag's array
constexpr float kPi = 3.14159265358979f;

// Unit cylinder: radius 1 around +Y, y in [0, 1], sides only (the joints' spheres cap it, so
// its inside never shows and its back faces are culled), counter-clockwise from outside.
void cylinder(int segments, std::vector<float>* v, std::vector<unsigned>* idx) {
  for (int i = 0; i <= segments; ++i) {
    const float a = 2 * kPi * i / segments, c = std::cos(a), s = std::sin(a);
    for (float y : {0.0f, 1.0f}) v->insert(v->end(), {c, y, s, c, 0, s});
  }
  for (unsigned i = 0; i < static_cast<unsigned>(segments); ++i) {
    const unsigned a = 2 * i, b = a + 1, c = a + 2, d = a + 3;
    idx->insert(idx->end(), {a, b, c, c, b, d});
  }
}

// Unit sphere (UV), radius 1; triangles wound counter-clockwise seen from outside (back faces
// are culled).
void sphere(int rings, int segments, std::vector<float>* v, std::vector<unsigned>* idx) {
  for (int r = 0; r <= rings; ++r) {
    const float phi = kPi * r / rings;
    for (int s = 0; s <= segments; ++s) {
      const float theta = 2 * kPi * s / segments;
      const float x = std::sin(phi) * std::cos(theta), y = std::cos(phi),
                  z = std::sin(phi) * std::sin(theta);
      v->insert(v->end(), {x, y, z, x, y, z});
    }
  }
  const unsigned row = static_cast<unsigned>(segments) + 1;
  for (unsigned r = 0; r < static_cast<unsigned>(rings); ++r)
    for (unsigned s = 0; s < static_cast<unsigned>(segments); ++s) {
      const unsigned a = r * row + s, b = a + row;
      idx->insert(idx->end(), {a, a + 1, b, a + 1, b + 1, b});
    }
}

// Unit disc on y = 0 facing up, radius 1.
void disc(int segments, std::vector<float>* v, std::vector<unsigned>* idx) {
  v->insert(v->end(), {0, 0, 0, 0, 1, 0});
  for (int i = 0; i <= segments; ++i) {
    const float a = 2 * kPi * i / segments;
    v->insert(v->end(), {std::cos(a), 0, std::sin(a), 0, 1, 0});
  }
  for (unsigned i = 1; i <= static_cast<unsigned>(segments); ++i)
    idx->insert(idx->end(), {0, i + 1, i});
}

}  // namespace

// Which instances can touch the pixels being drawn. A band of a progressive picture
// (render/progressive_view.h) is an eighth of the view or so, and a software rasteriser shades
// every instance's vertices and bins its triangles for every band: instances whose screen
// footprint lies outside the band are left out instead. The test is conservative: a ball's
// bounding box, projected; any corner at or behind the eye keeps the ball.
struct SkeletonRenderer::ClipTest {
  glm::mat4 view_projection;
  glm::vec4 viewport;  // x, y, width, height in pixels
  glm::vec4 clip;      // x0, y0, x1, y1 in pixels
  bool everything = true;

  bool meets(const glm::vec3& centre, float radius) const {
    if (everything) return true;
    glm::vec2 lo(1e30f), hi(-1e30f);
    for (int k = 0; k < 8; ++k) {
      const glm::vec3 corner =
          centre + radius * glm::vec3(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
      const glm::vec4 c = view_projection * glm::vec4(corner, 1);
      if (c.w <= 1e-4f) return true;
      const glm::vec2 ndc = glm::vec2(c) / c.w;
      const glm::vec2 px = glm::vec2(viewport.x, viewport.y) +
                           (ndc * 0.5f + 0.5f) * glm::vec2(viewport.z, viewport.w);
      lo = glm::min(lo, px);
      hi = glm::max(hi, px);
    }
    // One pixel of slack for rasterisation's rounding and anti-aliasing.
    return hi.x >= clip.x - 1 && lo.x <= clip.z + 1 && hi.y >= clip.y - 1 && lo.y <= clip.w + 1;
  }
};

namespace {

// Model matrix taking the unit cylinder onto the segment a -> b of the given radius.
glm::mat4 cylinderModel(const glm::vec3& a, const glm::vec3& b, float radius) {
  const glm::vec3 axis = b - a;
  const glm::vec3 dir = glm::normalize(axis);
  const glm::vec3 helper = std::abs(dir.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  const glm::vec3 u = glm::normalize(glm::cross(helper, dir));
  const glm::vec3 w = glm::cross(dir, u);
  // Columns: x -> radius * w, y -> the bone, z -> radius * u; keeps the winding outward.
  glm::mat4 m(1);
  m[0] = glm::vec4(radius * w, 0);
  m[1] = glm::vec4(axis, 0);
  m[2] = glm::vec4(radius * u, 0);
  m[3] = glm::vec4(a, 1);
  return m;
}

glm::mat4 scaleAt(const glm::vec3& centre, const glm::vec3& scale) {
  return glm::scale(glm::translate(glm::mat4(1), centre), scale);
}

}  // namespace

SkeletonRenderer::SkeletonRenderer(const GlApi& gl) : gl_(gl) {
  mesh_program_ = std::make_unique<ShaderProgram>(gl, "mesh.vert", "mesh.frag");
  ground_program_ = std::make_unique<ShaderProgram>(gl, "ground.vert", "ground.frag");
  flat_program_ = std::make_unique<ShaderProgram>(gl, "flat.vert", "flat.frag");
  gl.GenBuffers(1, &instance_buffer_);
  const auto mesh = [&](const auto& fill) {
    std::vector<float> v;
    std::vector<unsigned> idx;
    fill(&v, &idx);
    return makeMesh(v, idx);
  };
  cylinder_ = mesh([](auto* v, auto* idx) { cylinder(20, v, idx); });
  sphere_ = mesh([](auto* v, auto* idx) { sphere(12, 20, v, idx); });
  disc_ = mesh([](auto* v, auto* idx) { disc(32, v, idx); });
  // Ghosts are faint and many (each is a whole figure): a third of the triangles is enough for
  // them, and every one costs vertex work in each band of a progressive redraw.
  ghost_cylinder_ = mesh([](auto* v, auto* idx) { cylinder(10, v, idx); });
  ghost_sphere_ = mesh([](auto* v, auto* idx) { sphere(7, 12, v, idx); });

  for (GLuint* vao : {&ground_vao_, &trail_vao_}) {
    GLuint* buffer = vao == &ground_vao_ ? &ground_buffer_ : &trail_buffer_;
    gl.GenVertexArrays(1, vao);
    gl.GenBuffers(1, buffer);
    gl.BindVertexArray(*vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, *buffer);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  }
  gl.BindVertexArray(0);
}

SkeletonRenderer::~SkeletonRenderer() {
  for (Mesh* m : {&cylinder_, &sphere_, &disc_, &ghost_cylinder_, &ghost_sphere_}) {
    gl_.DeleteVertexArrays(1, &m->vao);
    const GLuint buffers[] = {m->vertices, m->indices};
    gl_.DeleteBuffers(2, buffers);
  }
  const GLuint vaos[] = {ground_vao_, trail_vao_};
  const GLuint buffers[] = {ground_buffer_, trail_buffer_, instance_buffer_};
  gl_.DeleteVertexArrays(2, vaos);
  gl_.DeleteBuffers(3, buffers);
}

SkeletonRenderer::Mesh SkeletonRenderer::makeMesh(const std::vector<float>& vertices,
                                                  const std::vector<unsigned>& indices) {
  Mesh m;
  m.index_count = static_cast<GLsizei>(indices.size());
  gl_.GenVertexArrays(1, &m.vao);
  gl_.BindVertexArray(m.vao);
  gl_.GenBuffers(1, &m.vertices);
  gl_.BindBuffer(GL_ARRAY_BUFFER, m.vertices);
  gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                 vertices.data(), GL_STATIC_DRAW);
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  gl_.EnableVertexAttribArray(1);
  gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                          reinterpret_cast<void*>(3 * sizeof(float)));
  gl_.GenBuffers(1, &m.indices);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.indices);
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(indices.size() * sizeof(unsigned)), indices.data(),
                 GL_STATIC_DRAW);
  // Per-instance attributes 2..6 come from the shared instance buffer, one step per instance.
  gl_.BindBuffer(GL_ARRAY_BUFFER, instance_buffer_);
  for (GLuint k = 0; k < 5; ++k) {
    gl_.EnableVertexAttribArray(2 + k);
    gl_.VertexAttribPointer(2 + k, 4, GL_FLOAT, GL_FALSE, kInstanceFloats * sizeof(float),
                            reinterpret_cast<void*>(4 * k * sizeof(float)));
    gl_.VertexAttribDivisor(2 + k, 1);
  }
  gl_.BindVertexArray(0);
  return m;
}

void SkeletonRenderer::drawInstances(const Mesh& mesh, const std::vector<glm::mat4>& models,
                                     const std::vector<glm::vec4>& colours) {
  if (models.empty()) return;
  instances_drawn_ += static_cast<int>(models.size());
  std::vector<float> data;
  data.reserve(models.size() * kInstanceFloats);
  for (size_t i = 0; i < models.size(); ++i) {
    const float* m = glm::value_ptr(models[i]);
    data.insert(data.end(), m, m + 16);
    data.insert(data.end(), {colours[i].r, colours[i].g, colours[i].b, colours[i].a});
  }
  gl_.BindBuffer(GL_ARRAY_BUFFER, instance_buffer_);
  gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(),
                 GL_STREAM_DRAW);
  gl_.BindVertexArray(mesh.vao);
  gl_.DrawElementsInstanced(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr,
                            static_cast<GLsizei>(models.size()));
}

void SkeletonRenderer::drawFigure(const std::vector<Capsule>& bones,
                                  const std::vector<Sphere>& joints, bool ghost,
                                  const ClipTest& visible) {
  std::vector<glm::mat4> models;
  std::vector<glm::vec4> cols;
  for (const Capsule& c : bones) {
    const float length = glm::length(c.b - c.a);
    if (length < 1e-6f || !visible.meets(0.5f * (c.a + c.b), 0.5f * length + c.radius)) continue;
    models.push_back(cylinderModel(c.a, c.b, c.radius));
    cols.push_back(c.colour);
  }
  drawInstances(ghost ? ghost_cylinder_ : cylinder_, models, cols);
  models.clear();
  cols.clear();
  for (const Sphere& s : joints) {
    if (!visible.meets(s.centre, s.radius)) continue;
    models.push_back(scaleAt(s.centre, glm::vec3(s.radius)));
    cols.push_back(s.colour);
  }
  drawInstances(ghost ? ghost_sphere_ : sphere_, models, cols);
}

void SkeletonRenderer::draw(const SceneFrame& scene, const OrbitCamera& camera, int x, int y,
                            int width, int height, glm::vec2 floor_centre, float floor_radius) {
  draw(scene, camera, x, y, width, height, floor_centre, floor_radius, {x, y, width, height});
}

void SkeletonRenderer::draw(const SceneFrame& scene, const OrbitCamera& camera, int x, int y,
                            int width, int height, glm::vec2 floor_centre, float floor_radius,
                            const PixelRect& clip) {
  instances_drawn_ = 0;
  gl_.Viewport(x, y, width, height);
  // glClear ignores the viewport: scissor it to ours (and to the clip), with depth writes on so
  // depth clears too. The scissor stays on for the drawing: outside it, nothing is touched.
  const int x0 = std::max(x, clip.x), y0 = std::max(y, clip.y);
  const int x1 = std::min(x + width, clip.x + clip.width);
  const int y1 = std::min(y + height, clip.y + clip.height);
  gl_.Enable(GL_SCISSOR_TEST);
  gl_.Scissor(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
  gl_.DepthMask(GL_TRUE);
  gl_.ClearColor(colours.background.r, colours.background.g, colours.background.b, 1);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl_.Enable(GL_DEPTH_TEST);
  gl_.DepthFunc(GL_LEQUAL);
  gl_.DepthMask(GL_TRUE);
  gl_.Disable(GL_BLEND);
  gl_.Disable(GL_CULL_FACE);
  const glm::mat4 view_projection =
      camera.projection(static_cast<float>(width) / std::max(1, height)) * camera.view();
  const float* vp = glm::value_ptr(view_projection);

  // Floor.
  ground_program_->use();
  gl_.UniformMatrix4fv(ground_program_->uniform("u_view_projection"), 1, GL_FALSE, vp);
  gl_.Uniform3fv(ground_program_->uniform("u_floor_colour"), 1, glm::value_ptr(colours.floor));
  gl_.Uniform3fv(ground_program_->uniform("u_line_colour"), 1, glm::value_ptr(colours.grid_line));
  gl_.Uniform3fv(ground_program_->uniform("u_background"), 1, glm::value_ptr(colours.background));
  gl_.Uniform1f(ground_program_->uniform("u_spacing"), scene.grid_spacing);
  gl_.Uniform1i(ground_program_->uniform("u_grid"), scene.grid_spacing > 0 ? 1 : 0);
  std::vector<glm::vec4> shadows;
  for (const ShadowBlob& s : scene.shadows) {
    if (static_cast<int>(shadows.size()) == kMaxShadows) break;
    shadows.push_back({s.centre_xz, s.radius, s.strength});
  }
  gl_.Uniform1i(ground_program_->uniform("u_shadow_count"), static_cast<GLint>(shadows.size()));
  // A disc holding every blob out to 3 radii (exp(-9): invisible beyond).
  glm::vec2 lo(1e30f), hi(-1e30f);
  for (const glm::vec4& b : shadows) {
    lo = glm::min(lo, glm::vec2(b.x, b.y) - 3 * b.z);
    hi = glm::max(hi, glm::vec2(b.x, b.y) + 3 * b.z);
  }
  const glm::vec3 reach =
      shadows.empty() ? glm::vec3(0) : glm::vec3(0.5f * (lo + hi), 0.5f * glm::length(hi - lo));
  gl_.Uniform3fv(ground_program_->uniform("u_shadow_reach"), 1, glm::value_ptr(reach));
  if (!shadows.empty())
    gl_.Uniform4fv(ground_program_->uniform("u_shadows"), static_cast<GLsizei>(shadows.size()),
                   glm::value_ptr(shadows[0]));
  const float fade[2] = {floor_centre.x, floor_centre.y};
  gl_.Uniform2fv(ground_program_->uniform("u_fade_centre"), 1, fade);
  gl_.Uniform1f(ground_program_->uniform("u_fade_radius"), floor_radius);
  const float r = floor_radius;
  const float quad[] = {fade[0] - r, 0, fade[1] - r, fade[0] + r, 0, fade[1] - r,
                        fade[0] - r, 0, fade[1] + r, fade[0] + r, 0, fade[1] + r};
  gl_.BindVertexArray(ground_vao_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, ground_buffer_);
  gl_.BufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STREAM_DRAW);
  gl_.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);

  // Marks on the floor: blended, slightly above it, not writing depth.
  gl_.Enable(GL_BLEND);
  gl_.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  gl_.DepthMask(GL_FALSE);
  if (scene.trail.size() >= 2) {
    // A ribbon along the root's path, as wide as a bone, so it shows at any zoom.
    const float half = 0.5f * std::max(0.004f, scene.bones.empty() ? 0.01f : scene.bones[0].radius);
    std::vector<float> ribbon;
    for (size_t i = 0; i < scene.trail.size(); ++i) {
      const glm::vec3 a = scene.trail[i == 0 ? 0 : i - 1];
      const glm::vec3 b = scene.trail[std::min(i + 1, scene.trail.size() - 1)];
      glm::vec2 d(b.x - a.x, b.z - a.z);
      const float len = glm::length(d);
      d = len > 1e-6f ? d / len : glm::vec2(1, 0);
      const glm::vec3 side(-d.y * half, 0, d.x * half),
          p = scene.trail[i] + glm::vec3(0, 0.002f, 0);
      const glm::vec3 l = p + side, rr = p - side;
      ribbon.insert(ribbon.end(), {l.x, l.y, l.z, rr.x, rr.y, rr.z});
    }
    flat_program_->use();
    gl_.UniformMatrix4fv(flat_program_->uniform("u_view_projection"), 1, GL_FALSE, vp);
    gl_.Uniform4fv(flat_program_->uniform("u_colour"), 1, glm::value_ptr(colours.trail));
    gl_.BindVertexArray(trail_vao_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, trail_buffer_);
    gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(ribbon.size() * sizeof(float)),
                   ribbon.data(), GL_STREAM_DRAW);
    gl_.DrawArrays(GL_TRIANGLE_STRIP, 0, static_cast<GLsizei>(ribbon.size() / 3));
  }
  mesh_program_->use();
  gl_.UniformMatrix4fv(mesh_program_->uniform("u_view_projection"), 1, GL_FALSE, vp);
  gl_.Uniform3fv(mesh_program_->uniform("u_camera"), 1, glm::value_ptr(camera.position()));
  gl_.Uniform1i(mesh_program_->uniform("u_unlit"), 1);
  {
    std::vector<glm::mat4> models;
    std::vector<glm::vec4> cols;
    for (const FloorDisc& d : scene.contacts) {
      models.push_back(
          scaleAt({d.centre_xz.x, 0.003f, d.centre_xz.y}, glm::vec3(d.radius, 1, d.radius)));
      cols.push_back(d.colour);
    }
    drawInstances(disc_, models, cols);
  }

  // The figure, opaque; then its ghosts over it, depth-tested against it but not writing depth
  // (so ghosts never hide one another's far side). Back faces are culled: hidden on the opaque
  // figure anyway, and a ghost's far side would otherwise be blended in under its near side
  // (and, with software GL, every ghost cost twice its pixels).
  gl_.Enable(GL_CULL_FACE);
  gl_.CullFace(GL_BACK);
  gl_.FrontFace(GL_CCW);
  gl_.Uniform1i(mesh_program_->uniform("u_unlit"), 0);
  gl_.Disable(GL_BLEND);
  gl_.DepthMask(GL_TRUE);
  ClipTest visible;
  visible.everything = !cull_to_clip || (x0 <= x && y0 <= y && x1 >= x + width && y1 >= y + height);
  visible.view_projection = view_projection;
  visible.viewport = glm::vec4(x, y, width, height);
  visible.clip = glm::vec4(x0, y0, x1, y1);
  drawFigure(scene.bones, scene.joints, false, visible);
  if (!scene.ghost_bones.empty() || !scene.ghost_joints.empty()) {
    gl_.Enable(GL_BLEND);
    gl_.DepthMask(GL_FALSE);
    drawFigure(scene.ghost_bones, scene.ghost_joints, true, visible);
    gl_.DepthMask(GL_TRUE);
    gl_.Disable(GL_BLEND);
  }
  gl_.Disable(GL_CULL_FACE);
  gl_.BindVertexArray(0);
  gl_.UseProgram(0);
  gl_.Disable(GL_SCISSOR_TEST);
  if (check_errors) throwOnGlErrors(gl_, "drawing a skeleton frame");
}

}  // namespace xmogen::render
