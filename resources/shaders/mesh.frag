#version 330 core
// Soft studio shading: hemisphere ambient (sky above, floor bounce below), one key light with a
// little specular, and a rim term that separates the figure from the floor. Unlit for markers.
in vec3 v_world;
in vec3 v_normal;
in vec4 v_colour;

uniform vec3 u_camera;
uniform int u_unlit;

out vec4 o_colour;

void main() {
  if (u_unlit == 1) {
    o_colour = v_colour;
    return;
  }
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 l = normalize(vec3(0.35, 1.0, 0.55));
  vec3 v = normalize(u_camera - v_world);
  float key = max(dot(n, l), 0.0);
  float hemi = 0.5 + 0.5 * n.y;
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0);
  float spec = pow(max(dot(n, normalize(l + v)), 0.0), 32.0);
  vec3 c = v_colour.rgb * (0.30 + 0.25 * hemi + 0.55 * key) + 0.12 * rim + 0.12 * spec;
  o_colour = vec4(min(c, vec3(1.0)), v_colour.a);
}
