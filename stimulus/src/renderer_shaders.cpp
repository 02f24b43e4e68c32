// The renderer's GLSL programs: one vertex shader, the shaded pass's three
// variants, the ROI mask pass and the per-vertex value pass.
#include <string>

#include "renderer_impl.hpp"

namespace persuade::stimulus {
namespace detail {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in float roi;
layout(location = 3) in vec2 contour;  // kappa_r, strength
uniform mat4 view;
uniform mat4 projection;
uniform vec3 eye_world;
uniform vec3 to_eye_ortho;
uniform int orthographic;
out vec3 eye_position;
out vec3 eye_normal;
out float roi_value;
out vec2 contour_value;
out float n_dot_v;
void main() {
  vec4 p = view * vec4(position, 1.0);
  eye_position = p.xyz;
  eye_normal = mat3(view) * normal;
  roi_value = roi;
  contour_value = contour;
  vec3 to_eye = orthographic == 1 ? to_eye_ortho : normalize(eye_world - position);
  n_dot_v = dot(normal, to_eye);
  gl_Position = projection * p;
}
)";

// Shaded pass, compiled once per variant (shade_fragment_source): LAMBERT 1
// with FLAT 0/1, or LAMBERT 0 for the line styles. llvmpipe runs both sides
// of a branch on a uniform under a lane mask, so one program with a runtime
// style switch paid for the contour code in every lambert pixel (about a
// fifth of the 4x MSAA draw; docs/rendering.md, "Where the 4x MSAA frame's
// time goes").
// Every image is grey, so the colour target is two-channel (GL_RG8):
// red = grey, green = coverage (1 on the surface, cleared to 0), which
// halves the bytes of every sample written, resolved and read back.
constexpr const char* kShadeFragmentBody = R"(
in vec3 eye_position;
in vec3 eye_normal;
in float roi_value;
in vec2 contour_value;
in float n_dot_v;
uniform vec3 light_eye;
uniform float ambient;
uniform float diffuse;
uniform float albedo;
uniform float surface_gray;
uniform float half_width_px;
uniform float threshold;
uniform int draw_suggestive;
uniform int draw_occluding;
out vec4 color;
// Coverage of a line of half width h centred on the zero set of f, from f's
// screen-space gradient: a line of constant pixel width.
float line_at_zero(float f, float h) {
  float g = length(vec2(dFdx(f), dFdy(f)));
  if (g <= 0.0) return 0.0;
  float distance_px = abs(f) / g;
  return 1.0 - clamp(distance_px - h + 0.5, 0.0, 1.0);
}
void main() {
#if LAMBERT
#if FLAT
  vec3 n = normalize(cross(dFdx(eye_position), dFdy(eye_position)));
  if (dot(n, -eye_position) < 0.0) n = -n;
#else
  vec3 n = normalize(eye_normal);
  if (!gl_FrontFacing) n = -n;
#endif
  float intensity = albedo * min(1.0, ambient + diffuse * max(dot(n, light_eye), 0.0));
  color = vec4(intensity, 1.0, 0.0, 1.0);
#else
  float ink = 0.0;
  if (draw_occluding == 1) ink = max(ink, line_at_zero(n_dot_v, half_width_px));
  if (draw_suggestive == 1) {
    float strength = contour_value.y;
    float fade = clamp((strength - threshold) / threshold, 0.0, 1.0);
    // Only the facing side: at n.v <= 0 the radial curvature is not seen.
    if (n_dot_v > 0.0) ink = max(ink, fade * line_at_zero(contour_value.x, half_width_px));
  }
  color = vec4(surface_gray * (1.0 - ink), 1.0, 0.0, 1.0);
#endif
}
)";

std::string shade_fragment_source(ShadeVariant variant) {
  return std::string("#version 330 core\n#define LAMBERT ") + (variant == kLines ? "0" : "1") +
         "\n#define FLAT " + (variant == kLambertFlat ? "1" : "0") + "\n" + kShadeFragmentBody;
}

// Single-sample pass: red = ROI, green = covered.
constexpr const char* kMaskFragment = R"(#version 330 core
in vec3 eye_position;
in vec3 eye_normal;
in float roi_value;
in vec2 contour_value;
in float n_dot_v;
out vec4 color;
void main() { color = vec4(roi_value >= 0.5 ? 1.0 : 0.0, 1.0, 0.0, 1.0); }
)";

// Single-sample pass of a per-vertex value v in [0, 1] (attribute 2),
// interpolated and quantised to 16 bits: red = high byte, green = low byte,
// blue = covered.
constexpr const char* kValueFragment = R"(#version 330 core
in vec3 eye_position;
in vec3 eye_normal;
in float roi_value;
in vec2 contour_value;
in float n_dot_v;
out vec4 color;
void main() {
  float q = floor(clamp(roi_value, 0.0, 1.0) * 65535.0 + 0.5);
  float hi = floor(q / 256.0);
  color = vec4(hi / 255.0, (q - 256.0 * hi) / 255.0, 1.0, 1.0);
}
)";

}  // namespace

ShadeVariant shade_variant(const RenderOptions& o) {
  if (o.style != RenderStyle::lambert) return kLines;
  return o.flat_shading ? kLambertFlat : kLambertSmooth;
}

}  // namespace detail

using namespace detail;

void Renderer::Impl::build_programs() {
  for (int v = 0; v < kShadeVariants; ++v) {
    shade_programs[v].reset(
        gl::build_program(kVertexShader, shade_fragment_source(ShadeVariant(v))));
  }
  mask_program.reset(gl::build_program(kVertexShader, kMaskFragment));
  value_program.reset(gl::build_program(kVertexShader, kValueFragment));
}

}  // namespace persuade::stimulus
