#version 330 core
// Instanced bones (unit cylinders), joints (unit spheres) and floor discs: one model matrix and
// one colour per instance.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 i_model0;
layout(location = 3) in vec4 i_model1;
layout(location = 4) in vec4 i_model2;
layout(location = 5) in vec4 i_model3;
layout(location = 6) in vec4 i_colour;

uniform mat4 u_view_projection;

out vec3 v_world;
out vec3 v_normal;
out vec4 v_colour;

void main() {
  mat4 model = mat4(i_model0, i_model1, i_model2, i_model3);
  vec4 world = model * vec4(a_position, 1.0);
  v_world = world.xyz;
  // Cylinders are scaled unevenly (radius across, length along): normals need the inverse
  // transpose. Degenerate instances never reach here (the scene drops zero-length bones).
  v_normal = transpose(inverse(mat3(model))) * a_normal;
  v_colour = i_colour;
  gl_Position = u_view_projection * world;
}
