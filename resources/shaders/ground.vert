#version 330 core
// The floor: one large quad on y = 0; everything on it is worked out per pixel.
layout(location = 0) in vec3 a_position;

uniform mat4 u_view_projection;

out vec3 v_world;

void main() {
  v_world = a_position;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
