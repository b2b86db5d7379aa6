#version 330 core
// Floor with an anti-aliased grid (line coverage from screen-space derivatives, so lines stay one
// pixel wide and do not shimmer at any zoom), soft contact shadows (Gaussian blobs, multiplied),
// and a fade into the background towards the edge of the floor.
in vec3 v_world;

uniform vec3 u_floor_colour;
uniform vec3 u_line_colour;
uniform vec3 u_background;
uniform float u_spacing;
uniform int u_grid;
uniform vec4 u_shadows[32];  // x, z, radius, strength
uniform int u_shadow_count;
uniform vec3 u_shadow_reach;  // x, z, radius: no blob darkens the floor outside this disc
uniform vec2 u_fade_centre;
uniform float u_fade_radius;

out vec4 o_colour;

void main() {
  vec2 p = v_world.xz;
  vec3 c = u_floor_colour;
  if (u_grid == 1) {
    vec2 q = p / u_spacing;
    vec2 d = abs(fract(q - 0.5) - 0.5) / max(fwidth(q), vec2(1e-6));
    float line = 1.0 - min(min(d.x, d.y), 1.0);
    // The two axes through the origin are drawn stronger: they show where the clip starts.
    vec2 a = abs(p) / max(fwidth(p), vec2(1e-6));
    float axis = 1.0 - min(min(a.x, a.y) / 1.5, 1.0);
    c = mix(c, u_line_colour, max(0.75 * line, axis));
  }
  float light = 1.0;
  // Most of the floor is far from every blob: skip the loop there (software GL pays for it).
  int count = length(p - u_shadow_reach.xy) < u_shadow_reach.z ? u_shadow_count : 0;
  for (int i = 0; i < count; ++i) {
    vec2 d = (p - u_shadows[i].xy) / u_shadows[i].z;
    light *= 1.0 - u_shadows[i].w * exp(-dot(d, d));
  }
  c *= light;
  float fade = smoothstep(0.55 * u_fade_radius, u_fade_radius, length(p - u_fade_centre));
  o_colour = vec4(mix(c, u_background, fade), 1.0);
}
